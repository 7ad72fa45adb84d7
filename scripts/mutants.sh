#!/usr/bin/env bash
# Mutation testing of the core: mutmut (configured in pyproject.toml's [tool.mutmut]: the modules and the fast
# tests it runs) breaks the code one mutant at a time; then the score per module and every surviving mutant.
#   bash scripts/mutants.sh            # run (results are cached in ../symsup-mutants; a rerun only redoes changes)
#   MUTANTS_JOBS=1 bash scripts/mutants.sh
#   bash scripts/mutants.sh --report   # only print the score of the last run
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/python -c "import mutmut" 2>/dev/null || .venv/bin/pip install -q -e '.[sim,test,mutation]'
export SYMSUP_CI=1  # the strict environment of CI: derandomised fuzzing, missing parts fail
if [[ "${1:-}" != "--report" ]]; then
    # mutmut copies the sources once and then tracks only the .py files: keep the rest of an existing copy (the
    # CIF grammar, bundled models) current
    .venv/bin/python - <<'PY'
import filecmp, shutil, tomllib
from pathlib import Path
cfg = tomllib.loads(Path("pyproject.toml").read_text())["tool"]["mutmut"]
dest = Path(cfg["mutants_dir"])
for root in cfg["source_paths"] if dest.is_dir() else []:
    for f in Path(root).rglob("*"):
        if f.is_file() and f.suffix not in (".py", ".pyc") and "__pycache__" not in f.parts:
            t = dest / f
            if not t.exists() or not filecmp.cmp(f, t, shallow=False):
                t.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(f, t)
PY
    # mutmut redraws one progress line; the log keeps it, the terminal gets its last state
    .venv/bin/mutmut run --max-children "${MUTANTS_JOBS:-$(nproc)}" "$@" </dev/null | tee ../symsup-mutants.log \
        | tr '\r' '\n' | awk 'NR % 200 == 0 { print; fflush() }' || true
fi
exec .venv/bin/python scripts/mutants_report.py
