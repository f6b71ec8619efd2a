#!/usr/bin/env bash
# All tests: set up (with test tools), then the linters and every test, including the
# node over real DDS and the colcon build of the package. ROS 2 processes started by the
# tests stay on this machine (localhost discovery) and each test module uses its own
# random ROS_DOMAIN_ID. The tests of the `ros2` command line (test/ros/test_ros2_cli.py)
# are skipped, with the reason, where setup_env.sh found neither the ros2cli wheels nor a
# `ros2` on PATH (GIWC_REQUIRE_ROS2CLI=1 fails them instead, as in CI).
# Usage: bash scripts/test.sh [pytest options...]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup_env.sh" --test
venv=${GIWC_VENV:-$root/.venv}
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export MPLBACKEND=Agg
cd "$root"
"$venv/bin/python" -m pytest -q -p no:cacheprovider test "$@"
