"""The README's generated demo block (benchmarks/readme_tables.demo) from a benchmarks/demo.py record."""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))

import readme_tables  # noqa: E402


def _summary(**kw):
    s = {"n_envs": 1024, "steps": 400, "supervised_violations": 0, "unsupervised_violations": 1988,
         "unsupervised_envs_violating": 700, "success_rate": 0.914, "unsupervised_success_rate": 0.91,
         "completed_rate": 0.84, "unsupervised_completed_rate": 0.81, "model_mismatches": 16, "detections": 43045,
         "mismatch_rate": 16 / 43045, "unsupervised_model_mismatches": 6, "unsupervised_detections": 40000,
         "unsupervised_mismatch_rate": 6 / 40000, "env_steps_per_second": 30462.0, "devices": 2,
         "unsupervised_env_steps_per_second": 17307.0, "compile_seconds": 10.1, "envs_failed": 0,
         "unsupervised_envs_failed": 512, "physical_failures": {"dropped": 0},
         "unsupervised_physical_failures": {"dropped": 700}, "failure_window": 200,
         "per_spec": {"ROTATE_FC": {"unsupervised_envs_violating": 300, "unsupervised_envs_failed_within_k": 100,
                                    "physical_consequence": True}}}
    return {**s, **kw}


def test_demo_block_reports_the_warm_run_both_wall_times_and_the_baseline():
    data = {"machine": {"git": "abc", "cpu": "cpu", "cores": 2},
            "runs": {"baseline": {"commit": "25bece9", "wall_seconds": 123.2,
                                  "summary": _summary(success_rate=0.35, unsupervised_success_rate=0.70,
                                                      model_mismatches=458, env_steps_per_second=16240.0)},
                     "cold": {"command": "bash scripts/demo.sh --json x", "wall_seconds": 95.4,
                              "summary": _summary(compile_seconds=60.2)},
                     "warm": {"command": "bash scripts/demo.sh --json y", "wall_seconds": 41.6,
                              "summary": _summary()}}}
    text = readme_tables.demo(data, None)
    assert "`bash scripts/demo.sh`" in text and "--baseline 25bece9" in text
    assert "| orientation reached (lifted, turned, held at rest) | **91.4%** | 91.0% |" in text
    assert "| envs with a physical failure | **0** | 512 (50.0%) |" in text and "| ROTATE_FC | 300 | 100 |" in text
    assert "16 of 43,045 (0.037%)" in text and "**0** | 1,988 (in 700 envs)" in text
    assert "cold cache 95 s (compile 60 s), warm cache 42 s (compile 10 s)" in text
    assert "458 model mismatches" in text and "35.0% supervised against 70.0%" in text
    assert "rollout.json" not in text
    page = "a\n<!-- generated: demo -->\nold\n<!-- /generated -->\nb\n"
    want = f"a\n<!-- generated: demo -->\n{text}\n<!-- /generated -->\nb\n"
    assert readme_tables.render(page, {"demo": text}) == want
