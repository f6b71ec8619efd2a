#!/usr/bin/env bash
# Set up everything giwc_planner needs on Debian 12, idempotently:
# Debian packages (libcdd-dev and libgmp-dev, for pycddlib), a virtual environment
# (GIWC_VENV, default .venv in the repository) and the pinned Python packages.
# Usage: bash scripts/setup_env.sh [--test]   (--test adds the test and lint tools)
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
requirements=(-r "$root/requirements.txt")
if [ "${1:-}" = "--test" ]; then
  requirements+=(-r "$root/requirements-test.txt")
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip
"$venv/bin/python" -m pip install -q --disable-pip-version-check "${requirements[@]}"
"$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps -e "$root" \
  2> >(grep -v -e '^ *!!' -e 'WheelFile' -e '^ *\*\*\*' >&2 || true)
echo "setup: ready ($venv)"
