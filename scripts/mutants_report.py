"""The score of the last mutmut run (scripts/mutants.sh): per module, of the mutants that were run, the share
killed (a test failed), timed out (the tests ran 3x longer than clean: an endless loop) or explained as
equivalent; "no tests" (no selected test reaches the function) counts against the score; "not run" mutants are
listed apart. Then each surviving mutant with its diff (``mutmut show``). Equivalent mutants are listed, with
the reason, in scripts/mutants_equivalent.txt (one ``name | mutated line | reason`` per line; an entry whose
name now names another mutant is reported and not counted). The table and the machine go to
benchmarks/results/mutants.{json,md} (the README's ``mutants`` block)."""
from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from mutants_projects import projects  # noqa: E402


def equivalent(path: Path = ROOT / "scripts" / "mutants_equivalent.txt") -> dict[str, tuple[str, str]]:
    """name -> (the mutated line, the reason) from ``name | line | reason`` lines: the name ends at the first
    `` | ``, the reason starts after the last one (a mutated line may hold `` | ``, a reason may not)."""
    out = {}
    for line in path.read_text().splitlines() if path.exists() else []:
        if line.strip() and not line.startswith("#"):
            name, rest = line.split(" | ", 1)
            mutated, reason = rest.rsplit(" | ", 1)
            out[name.strip()] = (mutated.strip(), reason.strip())
    return out


def _diff(p, name: str) -> str:
    shown = subprocess.run([str(ROOT / ".venv/bin/mutmut"), "show", name], cwd=p.root, capture_output=True,
                           text=True)
    return shown.stdout.strip() or shown.stderr.strip()


def _still_that_mutant(p, name: str, mutated: str) -> bool:
    """A listed name still names the mutant it was listed for: its diff adds the recorded line (mutmut numbers
    mutants per function, so an edit of the function renames them)."""
    added = [ln[1:].strip() for ln in _diff(p, name).splitlines() if ln.startswith("+") and not ln.startswith("+++")]
    return mutated in added


def main() -> int:
    from mutmut.stats import status_by_exit_code  # mutmut's own reading of a mutant's exit code
    known = equivalent()
    per_module: dict[str, Counter] = defaultdict(Counter)
    survivors = []
    stale: list[str] = []
    project_of = {}
    for module, p in ((m, proj) for proj in projects() for m in proj.config["only_mutate"]):
        meta = p.mutants / (module + ".meta")
        if not meta.exists():
            per_module[module]["not generated"] += 1
            continue
        for name, code in json.loads(meta.read_text())["exit_code_by_key"].items():
            status = status_by_exit_code[code]
            if status == "survived" and name in known:
                if _still_that_mutant(p, name, known[name][0]):
                    status = "equivalent"
                else:
                    stale.append(name)
            per_module[module][status] += 1
            if status in ("survived", "timeout", "suspicious", "no tests"):
                survivors.append((name, status))
                project_of[name] = p
    total = Counter()
    print(f"{'module':34} {'mutants':>8} {'not run':>8} {'killed':>7} {'timeout':>8} {'equiv.':>7} {'survived':>9} "
          f"{'no tests':>9} {'score':>7}")
    for module, c in per_module.items():
        total.update(c)
        print(row(module, c))
    print(row("all", total))
    save(per_module, total, survivors)
    others = [f"{name} ({status})" for name, status in survivors if status != "survived"]
    if others:
        print(f"\nnot killed, not survived ({len(others)}): " + ", ".join(others))
    if stale:
        print(f"\nlisted as equivalent but now another mutant (counted as survived; re-check them): {', '.join(stale)}")
    for name in (name for name, status in survivors if status == "survived"):
        print(f"\n--- survived: {name}")
        print(_diff(project_of[name], name))
    return 0


def save(per_module: dict[str, Counter], total: Counter, survivors: list[tuple[str, str]]) -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from runner import machine_info, machine_line
    from symsup.io.atomic import write_text_atomic
    data = {"machine": machine_info(), "command": "bash scripts/mutants.sh", "modules": {m: dict(c) for m, c in
            per_module.items()}, "total": dict(total), "survivors": [n for n, _ in survivors],
            "equivalent": {n: reason for n, (_, reason) in equivalent().items()},
            "tests": {p.name: p.config["pytest_add_cli_args_test_selection"] for p in projects()}}
    out = ROOT / "benchmarks" / "results" / "mutants"
    write_text_atomic(out.with_suffix(".json"), json.dumps(data, indent=1) + "\n")
    lines = [f"From `{data['command']}` ({machine_line(data['machine'])}). Score: of the mutants run, the share "
             "killed, timed out or equivalent.", "",
             "| module | mutants | not run | killed | timeout | equivalent | survived | no tests | score |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for label, c in [*per_module.items(), ("**all**", total)]:
        n, run, detected = counts(c)
        lines.append(f"| {label} | {n} | {n - run} | {c['killed']} | {c['timeout']} | {c['equivalent']} | "
                     f"{c['survived']} | {c['no tests']} | {100 * detected / run:.1f}% |" if run else
                     f"| {label} | {n} | {n} | | | | | | – |")
    write_text_atomic(out.with_suffix(".md"), "\n".join(lines) + "\n")


def counts(c: Counter) -> tuple[int, int, int]:
    """(mutants, run, detected): detected = killed + timeout + equivalent."""
    n = sum(c.values())
    run = n - c["not checked"] - c["not generated"]
    return n, run, c["killed"] + c["caught by type check"] + c["timeout"] + c["equivalent"]


def row(label: str, c: Counter) -> str:
    n, run, detected = counts(c)
    score = f"{100 * detected / run:.1f}%" if run else "–"
    return (f"{label:34} {n:8} {n - run:8} {c['killed']:7} {c['timeout']:8} {c['equivalent']:7} {c['survived']:9} "
            f"{c['no tests']:9} {score:>7}")


if __name__ == "__main__":
    sys.exit(main())
