#!/usr/bin/env bash
# Drive the snowplow graph through a simulated scenario: sets up and builds the workspace
# if needed (scripts/setup.sh), then runs scripts/demo.py. Arguments go to demo.py:
#   scripts/demo.sh                  the skid pad, until the scenario is over (or Ctrl-C)
#   scripts/demo.sh --duration 20    stop by itself after 20 s of driving
#   scripts/demo.sh --help           every option
set -euo pipefail
ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ws/scripts/setup.sh"
# shellcheck source=scripts/env.sh
source "$ws/scripts/env.sh"
exec python "$ws/scripts/demo.py" "$@"
