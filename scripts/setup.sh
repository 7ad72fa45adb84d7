#!/usr/bin/env bash
# Create .venv (once) and install the project with its simulation and test extras, at the tested versions
# (scripts/constraints.txt; bash scripts/lock.sh re-pins them). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
if [ ! -f .venv/.installed ] || [ pyproject.toml -nt .venv/.installed ] || [ setup.py -nt .venv/.installed ] \
   || [ scripts/constraints.txt -nt .venv/.installed ] || [ symsup/symbolic/_saturation.c -nt .venv/.installed ]; then
  .venv/bin/python -m pip install --quiet --upgrade pip
  .venv/bin/python -m pip install --quiet -c scripts/constraints.txt -e '.[sim,test]'
  touch .venv/.installed
fi
