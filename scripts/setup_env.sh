#!/usr/bin/env bash
# Set up everything giwc_planner needs on Debian 12, idempotently:
# Debian packages (libcdd-dev and libgmp-dev, for pycddlib), a virtual environment
# (GIWC_VENV, default .venv in the repository) and the pinned Python packages.
# Usage: bash scripts/setup_env.sh [--test]   (--test adds the test and lint tools)
#
# With --test, also the `ros2` command line (ros2 run/launch/node/param/service) for the
# tests that use it: the wheels of shared/ros2cli (see its README), installed into the
# venv when found at $GIWC_ROS2CLI_WHEELS, else <repository>/../shared/ros2cli/wheels,
# else /work/shared/ros2cli/wheels; without them a `ros2` already on PATH (ROS 2 from apt,
# /opt/ros/jazzy/setup.bash sourced) is used. Without either, those tests are skipped.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${GIWC_VENV:-$root/.venv}
missing=()
for pkg in libcdd-dev libgmp-dev python3-venv; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  echo "setup: apt-get install ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating virtual environment $venv"
  "${PYTHON:-python3}" -m venv "$venv"
fi
with_tests=0
[ "${1:-}" = "--test" ] && with_tests=1
requirements=(-r "$root/requirements.txt")
if [ "$with_tests" = 1 ]; then
  requirements+=(-r "$root/requirements-test.txt")
fi
pip=("$venv/bin/python" -m pip install -q --disable-pip-version-check)
"${pip[@]}" --upgrade pip
"${pip[@]}" "${requirements[@]}"
"${pip[@]}" --no-deps -e "$root" \
  2> >(grep -v -e '^ *!!' -e 'WheelFile' -e '^ *\*\*\*' >&2 || true)

# ---------------------------------------------------------------- ros2 command line
# The 15 wheels and their PyPI dependencies, exactly as shared/ros2cli/README.md says
# (--no-deps: their metadata names rosdep keys; --no-index: PyPI's unrelated `launch`
# must never be picked).
ros2cli_wheels=(ros2cli ros2run ros2pkg ros2topic ros2node ros2param ros2service
                ros2interface rosidl-runtime-py launch launch-xml launch-yaml launch-ros
                ros2launch composition-interfaces)
ros2cli_pypi=(osrf-pycommon==2.0.2 psutil packaging argcomplete pyyaml numpy)

find_ros2cli_wheels() {
  if [ -n "${GIWC_ROS2CLI_WHEELS:-}" ]; then
    if [ ! -d "$GIWC_ROS2CLI_WHEELS" ]; then
      echo "setup: GIWC_ROS2CLI_WHEELS=$GIWC_ROS2CLI_WHEELS is not a directory" >&2
      return 1
    fi
    (cd "$GIWC_ROS2CLI_WHEELS" && pwd)
    return 0
  fi
  local dir
  for dir in "$root/../shared/ros2cli/wheels" /work/shared/ros2cli/wheels; do
    if [ -d "$dir" ]; then
      (cd "$dir" && pwd)
      return 0
    fi
  done
}

# Exit 0 if every wheel of $1 is installed at its version, with osrf-pycommon 2.0.2.
ros2cli_installed() {
  "$venv/bin/python" - "$1" <<'PYTHON'
import importlib.metadata as metadata
import pathlib
import sys

wanted = {'osrf_pycommon': '2.0.2'}
for wheel in pathlib.Path(sys.argv[1]).glob('*.whl'):
    name, version = wheel.name.split('-')[:2]
    wanted[name] = version
try:
    sys.exit(0 if all(metadata.version(n) == v for n, v in wanted.items()) else 1)
except metadata.PackageNotFoundError:
    sys.exit(1)
PYTHON
}

if [ "$with_tests" = 1 ]; then
  wheels=$(find_ros2cli_wheels)
  if [ -n "$wheels" ]; then
    if [ -x "$venv/bin/ros2" ] && ros2cli_installed "$wheels"; then
      echo "setup: ros2 command line already installed ($venv/bin/ros2)"
    else
      echo "setup: installing the ros2 command line from $wheels"
      "${pip[@]}" "${ros2cli_pypi[@]}"
      "${pip[@]}" --no-index --find-links "$wheels" --no-deps "${ros2cli_wheels[@]}"
    fi
  elif command -v ros2 >/dev/null; then
    echo "setup: no ros2cli wheels found; the tests use $(command -v ros2)"
  else
    echo "setup: no ros2cli wheels (GIWC_ROS2CLI_WHEELS, $root/../shared/ros2cli/wheels," \
         "/work/shared/ros2cli/wheels) and no ros2 on PATH: the tests that need the ros2" \
         "command line will be skipped"
  fi
fi
echo "setup: ready ($venv)"
