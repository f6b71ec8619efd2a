#!/usr/bin/env bash
# The main job: set up, then plan a built-in scenario (default flat_straight) and write
# the MCAP recording and PNG figures to out/<scenario>/.
# Usage: bash scripts/demo.sh [SCENARIO] [giwc-plan options...]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup_env.sh"
venv=${GIWC_VENV:-$root/.venv}
scenario=${1:-flat_straight}
shift || true
exec "$venv/bin/giwc-plan" "$scenario" --out "$root/out/$scenario" --verify "$@"
