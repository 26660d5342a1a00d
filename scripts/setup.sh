#!/usr/bin/env bash
# Install what artprof needs on a fresh Debian/Ubuntu machine (as root): the system packages
# (SWI-Prolog, Mesa EGL/OSMesa for headless MuJoCo) and a virtual environment in .venv with the
# Python packages. `--dev` adds the test tools (and a Java runtime for the HermiT check, Chromium
# for the viewer test).
# Safe to run again: it installs only what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

dev=0
[ "${1:-}" = "--dev" ] && dev=1

packages=(swi-prolog-nox libegl1 libegl-mesa0 libgl1 libosmesa6 libglx-mesa0 python3-venv)
# HermiT (the ontology consistency test) runs on Java; any JRE on PATH will do.
if [ "$dev" = 1 ] && ! command -v java >/dev/null 2>&1; then packages+=(default-jre-headless); fi
# The viewer test (tests/test_viewer.py) opens a recording in the Rerun web viewer in headless
# Chromium; any Chromium on PATH will do.
if [ "$dev" = 1 ] && ! command -v chromium >/dev/null 2>&1; then packages+=(chromium); fi
missing=()
for pkg in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing system packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

python=${PYTHON:-python3}
"$python" -c 'import sys; assert sys.version_info >= (3, 11), "artprof needs Python 3.11+"'
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$python" -m venv .venv
fi
export PIP_DISABLE_PIP_VERSION_CHECK=1
pip_install() {
  # pip's own chatter goes to a log that is shown only when the install fails.
  .venv/bin/pip install -q "$@" >.venv/pip.log 2>&1 || { cat .venv/pip.log >&2; exit 1; }
}
# torch first and pinned: a plain `torch` would pull a multi-GB CUDA build.
pip_install "torch==2.13.0"
if [ "$dev" = 1 ]; then pip_install -e ".[dev]"; else pip_install -e .; fi
.venv/bin/python -c "import artprof, pyswip, zenoh, mujoco, msgspec" || {
  echo "setup: the Python packages did not install" >&2
  exit 1
}
echo "setup: ready (.venv)"
