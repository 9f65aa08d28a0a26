#!/usr/bin/env bash
# Three simulated trucks and the district map service on one machine (scripts/fleet_demo.py):
#   scripts/fleet_demo.sh [--out-dir results/fleet_demo]   writes district.{sqlite,geojson,gpkg,png}
set -euo pipefail
ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ws/scripts/setup.sh"
# shellcheck source=scripts/env.sh
source "$ws/scripts/env.sh"
export PYTHONPATH="$ws/scripts:$ws/tests${PYTHONPATH:+:$PYTHONPATH}"
exec python "$ws/scripts/fleet_demo.py" "$@"
