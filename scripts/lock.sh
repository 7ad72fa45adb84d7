#!/usr/bin/env bash
# Re-pin scripts/constraints.txt: install the project with every extra into a fresh venv, unconstrained (the
# newest releases the requirements in pyproject.toml allow), and freeze it. Then run the tests and commit.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$PY" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --upgrade pip
"$work/venv/bin/python" -m pip install --quiet '.[sim,test,bench,plot]'
{
  sed -n '1,/^# the tests and commit/p' scripts/constraints.txt
  "$work/venv/bin/python" -m pip freeze | grep -vi '^symsup[ =@]'
} > "$work/constraints.txt"
mv "$work/constraints.txt" scripts/constraints.txt
echo "scripts/constraints.txt: $(grep -vc '^#' scripts/constraints.txt) packages pinned"
