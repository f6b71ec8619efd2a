#!/usr/bin/env bash
# All tests: set up (with test tools), then the linters and every test, including the
# node over real DDS and the colcon build of the package. ROS 2 processes started by the
# tests stay on this machine (localhost discovery) and each test module uses its own
# random ROS_DOMAIN_ID. The tests of the `ros2` command line (test/ros/test_ros2_cli.py)
# are skipped, with the reason, where setup_env.sh found neither the ros2cli wheels nor a
# `ros2` on PATH (GIWC_REQUIRE_ROS2CLI=1 fails them instead, as in CI).
# The tests run on GIWC_TEST_WORKERS pytest-xdist workers (default: two per core, at most
# eight, since the ROS modules spend much of their time waiting on discovery and real time;
# 0 runs them in this process), one test module per worker at a time, the longest modules
# first (test/conftest.py); BLAS stays single-threaded, as in the planning process.
# Usage: bash scripts/test.sh [pytest options...]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup_env.sh" --test
venv=${GIWC_VENV:-$root/.venv}
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export MPLBACKEND=Agg
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1} OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
export MKL_NUM_THREADS=${MKL_NUM_THREADS:-1}
# Python caches compiled modules (__pycache__, ignored by git) even where the environment
# says not to: the run starts about a hundred Python processes (nodes, planning processes,
# the ros2 command line), and each one compiled the package from source again (0.4-0.5 s
# of CPU for the planning stack), as each pytest worker compiled every test module.
unset PYTHONDONTWRITEBYTECODE
cd "$root"
# GNU nproc reports OMP_NUM_THREADS (set to 1 above) instead of the cores: leave it out.
cores=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)
workers=${GIWC_TEST_WORKERS:-$(( 2 * cores < 8 ? 2 * cores : 8 ))}
"$venv/bin/python" -m pytest -q -p no:cacheprovider -n "$workers" \
    --dist loadfile --no-loadscope-reorder test "$@"
