#!/usr/bin/env bash
# Mutation testing of the core: mutmut breaks the code one mutant at a time and runs the tests that reach it; then
# the score per module and every surviving mutant. Two runs (scripts/mutants_projects.py): the symsup modules
# (pyproject.toml's [tool.mutmut]) and the jaxsim ones ([tool.symsup.mutants-jaxsim]).
#   bash scripts/mutants.sh            # run both (results are cached beside the checkout; a rerun redoes changes)
#   bash scripts/mutants.sh symsup     # run one of them
#   MUTANTS_JOBS=1 bash scripts/mutants.sh
#   bash scripts/mutants.sh --report   # only print the score of the last runs
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/python -c "import mutmut" 2>/dev/null || .venv/bin/pip install -q -e '.[sim,test,mutation]'
export SYMSUP_CI=1  # the strict environment of CI: derandomised fuzzing, missing parts fail
# every jaxsim mutant runs in a fresh process: JAX's persistent cache spares it the XLA compilations of the
# clean tables (about a third of a mutant's time; a mutant that changes the traced program compiles its own)
export JAX_COMPILATION_CACHE_DIR="$PWD/../symsup-mutants-jax-cache"
export JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0 JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES=-1
MUTMUT="$PWD/.venv/bin/mutmut"
if [[ "${1:-}" != "--report" ]]; then
    only="${1:-}"
    .venv/bin/python scripts/mutants_projects.py prepare | while read -r name dir; do
        [[ -z "$only" || "$only" == "$name" ]] || continue
        echo "== mutmut: $name ($dir)"
        # mutmut redraws one progress line; the log keeps it, the terminal gets every 200th state
        (cd "$dir" && "$MUTMUT" run --max-children "${MUTANTS_JOBS:-$(nproc)}" </dev/null) \
            | tee "../symsup-mutants-$name.log" | tr '\r' '\n' | awk 'NR % 200 == 0 { print; fflush() }' || true
    done
fi
exec .venv/bin/python scripts/mutants_report.py
