#!/usr/bin/env bash
# Set up and build the workspace. Idempotent: a second run with nothing changed only
# checks stamps and returns in seconds.
#
#   scripts/setup.sh            install what is missing, then colcon build if src/ changed
#   scripts/setup.sh --rebuild  force the colcon build
#
# Two modes:
#   * /opt/ros/jazzy exists (a truck computer with a normal Jazzy install): source it,
#     make .venv with the system site packages and add only the pure-Python extras
#     (rosbags, pyserial, pytest, ...) tagged "# also-with-apt-ros" in requirements.txt.
#   * otherwise: .venv gets ROS 2 Jazzy itself from the pinned ros-jazzy-* PyPI wheels
#     (CPython 3.11 only), plus colcon and everything else in requirements.txt.
# Afterwards `source scripts/env.sh` gives a shell in which the nodes run.
set -euo pipefail

ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$ws/.venv"
pins="$ws/requirements.txt"
rebuild=0
[[ "${1:-}" == "--rebuild" ]] && rebuild=1

log() { printf '[setup] %s\n' "$*" >&2; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

if [[ -f /opt/ros/jazzy/setup.bash ]]; then
  mode=apt-ros
  python="${SNOWPLOW_PYTHON:-/usr/bin/python3}"
else
  mode=wheels
  python="${SNOWPLOW_PYTHON:-$(command -v python3.11 || command -v python3 || true)}"
fi
[[ -n "$python" && -x "$python" ]] || die "no python3 found (set SNOWPLOW_PYTHON)"

if [[ "$mode" == wheels ]]; then
  pyver="$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
  [[ "$pyver" == 3.11 ]] || die "the ros-jazzy-* wheels are built for CPython 3.11 only; \
$python is $pyver. Install python3.11 or set SNOWPLOW_PYTHON to one."
fi

# --- 0. the Debian packages that tests and tools need (scripts/debian-packages.txt) ------
# Installed once with apt-get; skipped when every one is present (dpkg-query).
debs="$ws/scripts/debian-packages.txt"
if [[ -f "$debs" ]]; then
  mapfile -t wanted < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$debs")
  missing=()
  for deb in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$deb" 2>/dev/null | grep -q 'install ok installed' \
      || missing+=("$deb")
  done
  if (( ${#missing[@]} )); then
    command -v apt-get >/dev/null || die "missing Debian packages ${missing[*]} and no apt-get"
    sudo=(); (( EUID == 0 )) || sudo=(sudo)
    log "installing Debian packages: ${missing[*]}"
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}" >&2
  fi
fi

# --- 1. the virtual environment and the pinned packages --------------------------------
if [[ ! -x "$venv/bin/python" ]]; then
  log "creating $venv ($mode)"
  if [[ "$mode" == apt-ros ]]; then
    "$python" -m venv --system-site-packages "$venv"
  else
    "$python" -m venv "$venv"
  fi
fi

# The stamp holds the hash of the pins and the mode: pip only runs when either changed.
stamp="$venv/.snowplow-pins"
want="$mode $(sha256sum "$pins" | cut -d' ' -f1)"
if [[ "$(cat "$stamp" 2>/dev/null)" != "$want" ]]; then
  if [[ "$mode" == apt-ros ]]; then
    reqs="$venv/.requirements-apt-ros.txt"
    grep -E '# also-with-apt-ros' "$pins" | sed 's/ *#.*$//' > "$reqs"
  else
    reqs="$pins"
  fi
  log "installing pinned packages from requirements.txt (first run: a few minutes)"
  "$venv/bin/python" -m pip install --disable-pip-version-check -q "$(grep -E '^pip==' "$pins")"
  "$venv/bin/python" -m pip install --disable-pip-version-check -q -r "$reqs"
  echo "$want" > "$stamp"
  rebuild=1
fi

# --- 2. the wheels' CMake exports -------------------------------------------------------
# The ros-jazzy-* wheels were built in a manylinux container whose CPython lived in
# /opt/python/cp311-cp311. Their exported CMake targets
# (share/*/cmake/*Export.cmake, e.g. export_std_msgs__rosidl_generator_pyExport.cmake)
# still name that interpreter's include directories as INTERFACE_INCLUDE_DIRECTORIES.
# Those paths do not exist here, and CMake refuses to generate a project that links a
# target with a missing include directory, so friction_msgs would not build. Point them
# at this venv's real Python and numpy include directories. Idempotent: once rewritten,
# the foreign paths are gone and grep finds nothing.
if [[ "$mode" == wheels ]]; then
  foreign_py=/opt/python/cp311-cp311/include/python3.11
  foreign_np=/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include
  mapfile -t exports < <(grep -rlF /opt/python/cp311-cp311 "$venv/share" \
    --include='*.cmake' 2>/dev/null || true)
  if (( ${#exports[@]} )); then
    real_py="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
    real_np="$("$venv/bin/python" -c 'import numpy; print(numpy.get_include())')"
    [[ -f "$real_py/Python.h" ]] || die "Python headers not found in $real_py \
(install the python3.11 development package)"
    log "pointing ${#exports[@]} CMake exports at $real_py and $real_np"
    sed -i -e "s#$foreign_np#$real_np#g" -e "s#$foreign_py#$real_py#g" "${exports[@]}"
    rebuild=1
  fi
fi

# --- 3. colcon build, only when the sources changed --------------------------------------
# shellcheck source=scripts/env.sh
source "$ws/scripts/env.sh"
src_hash="$(cd "$ws" && find src colcon.meta -type f -not -name '*.pyc' -not -path '*/__pycache__/*' -not -path '*.egg-info/*' \
  -print0 | sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1)"
build_stamp="$ws/install/.snowplow-src"
if (( rebuild )) || [[ "$(cat "$build_stamp" 2>/dev/null)" != "$src_hash" ]]; then
  log "colcon build"
  (cd "$ws" && "$venv/bin/python" -m colcon build --base-paths src \
     --metas colcon.meta --event-handlers console_cohesion- summary+ >&2)
  echo "$src_hash" > "$build_stamp"
else
  log "workspace is up to date"
fi
