#!/usr/bin/env bash
# Set up a fresh machine (Debian 12, Python 3.11, root): system packages, .venv, seatmodel.
# Idempotent: a second run installs nothing new.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
# System packages: gcc and binutils build the FMUs' binaries; libtbb12 for the native ecos
# host (ecospy), libosmesa6 for offscreen pictures, bubblewrap for the test that runs the FMU
# in a sandbox without Python; Debian's own Python also needs venv and its shared libpython
# for FMUs built by pythonfmu (a user's own Python model, examples/); mingw-w64 builds SeatedHuman.fmu's win64 binaries, wine
# (64-bit) runs their tests.
apt_pkgs=(gcc libc6-dev binutils libtbb12 libosmesa6 bubblewrap gcc-mingw-w64-x86-64 wine wine64)
if [ "$(command -v "$PYTHON")" = "/usr/bin/python3" ]; then
  apt_pkgs+=(python3-venv python3-dev)
fi
missing=()
for p in "${apt_pkgs[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "installing system packages: ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    echo "warning: missing system packages (${missing[*]}); install them as root" >&2
  fi
fi

if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
stamp=.venv/.seatmodel-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ] || [ setup.py -nt "$stamp" ]; then
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e ".[dev]"
  touch "$stamp"
fi
