#!/usr/bin/env bash
# The project's whole check, exactly what CI runs: install, lint, type-check, all tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --dev
export MUJOCO_GL="${MUJOCO_GL:-egl}"
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/mypy
if [ "$#" -gt 0 ]; then
    exec .venv/bin/python -m pytest "$@"
fi
# the fast lane first (unit tests, about a minute): a broken unit fails here, before the
# end-to-end runs start; then everything slow or spawning processes, which CI never skips
.venv/bin/python -m pytest -m "not slow and not integration"
.venv/bin/python -m pytest -m "slow or integration"
