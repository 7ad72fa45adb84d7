#!/usr/bin/env bash
# What a user installs: build the wheel, install it (not editable) into a fresh venv at the tested versions,
# and run the command line from a folder outside the checkout: a .gen problem, a CIF model, --reduce,
# explain, dot and demo --no-sim.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
root=$PWD
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "wheel smoke test in $work"
"$PY" -m pip wheel --quiet --no-deps -w "$work/dist" .
"$PY" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet -c scripts/constraints.txt "$work"/dist/symsup-*.whl rich
cd "$work"
installed=$("$work/venv/bin/python" -c 'import symsup, os; print(os.path.dirname(symsup.__file__))')
case "$installed" in "$root"*) echo "symsup imported from the checkout ($installed), not the wheel"; exit 1;; esac
S="$work/venv/bin/symsup"
check() {  # check PATTERN COMMAND...: run, and require PATTERN in its stdout
  local pattern=$1; shift
  local out
  out=$("$@") || { echo "FAILED (exit $?): $*"; exit 1; }
  grep -q -- "$pattern" <<<"$out" || { echo "FAILED: '$pattern' not in the output of: $*"; echo "$out"; exit 1; }
  echo "ok: $*"
}
check "M1.gen" "$S" example small-factory sf
check '"controlled_states": 12' "$S" synth --plant sf/M1.gen sf/M2.gen --spec sf/BUF.gen sf/BR.gen --json -q -o sf/SUP.gen
check '"controlled_states": 12' "$S" synth --plant sf/M1.gen sf/M2.gen --spec sf/BUF.gen sf/BR.gen --method explicit --json -q
check '"reduced_states"' "$S" synth --plant sf/M1.gen sf/M2.gen --spec sf/BUF.gen sf/BR.gen --reduce --json -q -o sf/R.gen
check "digraph" "$S" dot --plant sf/M1.gen sf/M2.gen --spec sf/BUF.gen sf/BR.gen
check "manipulation4.cif" "$S" example manipulation4 m4
check '"controlled_states": 277830' "$S" synth m4/manipulation4.cif --json -q -o m4/controlled.cif
check "supervisor automaton" cat m4/controlled.cif
check "misaligned_4" "$S" explain --plant m4/plant_*.gen --spec m4/spec_*.gen -q \
  --state Contact.Contact.Contact.Contact.4.Loose.Idle.ok.ok.ok.2.0.Open --event relocate_4
check '"minimal_admitted": false' "$S" synth --plant m4/plant_*.gen --spec m4/spec_*.gen --minimal m4/A_retry.gen --json -q
check "controlled_states" "$S" demo --no-sim
echo "wheel smoke test passed"
