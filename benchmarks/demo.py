"""The README's main command measured end to end: ``bash scripts/demo.sh`` with a cold and a warm compilation
cache, and optionally a baseline commit's ``symsup demo`` on the same machine in the same run.

    python benchmarks/demo.py --baseline 25bece9 --out benchmarks/results/demo.json

Each run is a child process on the demo's defaults (1,024 environments × 400 steps); the record keeps its wall
time (the child's whole life, set-up included for ``scripts/demo.sh``) and the demo's own JSON summary. The cold
run gets a fresh, empty cache folder (``SYMSUP_CACHE_DIR``), the warm run the same folder again. The baseline runs
``python -m symsup demo`` from a temporary ``git worktree`` of the given commit with this checkout's virtual
environment (its tree first on ``PYTHONPATH``, this checkout's built native kernel copied in).
``--figures DIR`` is where the warm run writes its plots; ``--scenario NAME`` (and ``--size N``, the scenario's size
option) run the demo of another scenario (``python benchmarks/demo.py --scenario fixture --out
benchmarks/results/fixture_demo.json``).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from runner import machine_info  # noqa: E402

MODULES = ("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy")
KEYS = ("success_rate", "unsupervised_success_rate", "supervised_violations", "unsupervised_violations",
        "supervised_envs_violating", "unsupervised_envs_violating", "unsupervised_detections",
        "unsupervised_mismatch_rate", "unsupervised_completed_rate", "supervised_env_steps",
        "model_mismatches", "unsupervised_model_mismatches", "detections", "mismatch_rate", "resynchronised",
        "env_steps_per_second", "unsupervised_env_steps_per_second", "compile_seconds", "first_run_seconds",
        "synthesis_seconds", "wall_seconds", "completed_rate", "blocked", "devices", "n_envs", "steps", "agents",
        "envs_failed", "unsupervised_envs_failed", "physical_failures", "unsupervised_physical_failures",
        "failure_window", "per_spec", "scenario", "clamps", "fences", "robots", "max_deviation_mm", "programs_loaded")


def run(argv: list[str], cwd: Path, env: dict[str, str], json_path: Path) -> dict:
    """Run one demo child; its wall time, load average before it, exit status and summary keys."""
    load = [round(x, 2) for x in os.getloadavg()]
    t = time.perf_counter()
    p = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    rec = {"command": " ".join(argv), "wall_seconds": round(wall, 2), "load_average_before": load,
           "returncode": p.returncode}
    if p.returncode:
        rec["error"] = p.stderr.strip().splitlines()[-1:] if p.stderr.strip() else []
        return rec
    summary = json.loads(json_path.read_text())
    rec["summary"] = {k: summary[k] for k in KEYS if k in summary}
    if "machine" in summary:
        rec["commit"] = summary["machine"].get("commit")
    return rec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", help="a commit to measure first (git worktree)")
    ap.add_argument("--figures", default=str(ROOT / "docs" / "figures"))
    ap.add_argument("--out", default=str(HERE / "results" / "demo.json"))
    ap.add_argument("--scenario", default="fingers", help="the demo's --scenario")
    ap.add_argument("--size", type=int, help="the scenario's size option (its --agents, --clamps, …)")
    ap.add_argument("--clamps", type=int, help="the fixture demo's --clamps (as --size)")
    args = ap.parse_args()
    from symsup.demo import SCENARIOS

    size = args.size if args.size is not None else args.clamps
    scenario = ["--scenario", args.scenario] + ([f"--{SCENARIOS[args.scenario].size}", str(size)] if size else [])
    out: dict = {"command": " ".join(["python benchmarks/demo.py", *sys.argv[1:]]), "machine": machine_info(MODULES),
                 "runs": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base_env = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "SYMSUP_CACHE_DIR")}
        if args.baseline:
            tree = tmp / "baseline"
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), args.baseline],
                           check=True, capture_output=True)
            for so in ROOT.glob("symsup/**/*.so"):  # the built native kernel (not in git)
                (tree / so.relative_to(ROOT)).write_bytes(so.read_bytes())
            try:
                env = dict(base_env, PYTHONPATH=str(tree))
                rec = run([str(ROOT / ".venv" / "bin" / "python"), "-m", "symsup", "demo", "--json",
                           str(tmp / "base.json"), "--out-dir", str(tmp / "base")], tree, env, tmp / "base.json")
                rec["commit"] = args.baseline
                out["runs"]["baseline"] = rec
            finally:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                               capture_output=True)
        env = dict(base_env, SYMSUP_CACHE_DIR=str(tmp / "cache"))
        for name, figures in (("cold", str(tmp / "cold")), ("warm", args.figures)):
            out["runs"][name] = run(["bash", "scripts/demo.sh", *scenario, "--json", str(tmp / f"{name}.json"),
                                     "--out-dir", figures], ROOT, env, tmp / f"{name}.json")
            print(name, json.dumps(out["runs"][name]), flush=True)
    from symsup.io.atomic import write_text_atomic
    write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
