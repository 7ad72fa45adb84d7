"""The README's generated tables: number formatting of counts of any size, block replacement, summaries."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH))

import readme_tables  # noqa: E402
from synthesis import sci  # noqa: E402


@pytest.mark.parametrize("n, shown", [(10 ** 6, "1.00e+06"), (3 * 10 ** 15, "3.00e+15"),
                                      (314159 * 10 ** 300, "3.14e+305"), (999_600 * 10 ** 400, "1.00e+406"),
                                      (123_456 * 10 ** 2000, "1.23e+2005"), (10 ** 2000, "1.00e+2000")])
def test_sci_formats_exact_integers_of_any_size(n, shown):
    """Three significant digits and the exact exponent, beyond the float range too (no OverflowError)."""
    assert sci(n) == shown


def test_render_replaces_only_the_marked_blocks():
    text = ("intro\n<!-- generated: a -->\nold a\n<!-- /generated -->\nmiddle\n"
            "<!-- generated: b -->\nold b\n<!-- /generated -->\nend\n")
    out = readme_tables.render(text, {"a": "new a"})
    assert out == text.replace("old a", "new a")
    assert readme_tables.render(out, {"a": "new a"}) == out


def _row(family, params, tool, seconds, status="ok", product=None):
    return {"family": family, "params": params, "tool": tool, "variant": "default", "status": status,
            "seconds": seconds, "product_states": product, "cap_seconds": 60}


def test_scoreboard_picks_the_largest_size_each_tool_finished():
    rows = [_row("f", [1], "libfaudes", 1.0, product=100), _row("f", [1], "symbolic", 0.01, product=100),
            _row("f", [1], "explicit", 0.1, product=100),
            _row("f", [2], "libfaudes", 50.0, product=10 ** 5), _row("f", [2], "symbolic", 0.1, product=10 ** 5),
            _row("f", [2], "explicit", 0.5, product=10 ** 5),
            _row("f", [3], "libfaudes", 60, status="timeout", product=10 ** 7),
            _row("f", [3], "symbolic", 2.0, product=10 ** 7)]
    data = {"rows": rows, "settings": {"cap": 60, "command": "c"}, "finished_at": "t", "machine": {}}
    line = readme_tables.scoreboard(data).splitlines()[-1]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[:4] == ["f", "2", "100000", "50.0"]
    assert cells[6] == "**500×**"
    assert cells[7:] == ["3", "1.00e+07", "2.000"]
    worst = readme_tables.symbolic_vs_explicit(data)
    assert "0.20" in worst and "[2]" in worst  # 0.1 / 0.5 beats 0.01 / 0.1 only above 10^4 states


def test_shielded_rl_block_shows_the_last_evaluation_and_when_the_targets_were_reached():
    row = lambda steps, ret, viol, ok=1.0, failed=0: {"env_steps": steps, "return": ret, "success_rate": ok,  # noqa
                                                      "violations": viol, "physical_failures": failed,
                                                      "env_steps_per_second": 1000.0}
    task = {"optimum": 100.0, "ppo": {"episode_length": 50}, "closed_loop_states": 7,
            "shielded": [row(10, 50.0, 0), row(20, 96.0, 0), row(30, 94.0, 0)],
            "unshielded": [row(10, 40.0, 5), row(30, 99.0, 12)]}
    fingers = {"optimum": None, "scripted_success_rate": 0.9, "shielded": [row(5, 0.5, 0, 0.5), row(9, 2.0, 0, 0.85)],
               "shaped": [row(5, 1.5, 0, 0.9)], "unshielded": [row(5, -1.0, 3, 0.1, 7)]}
    text = readme_tables.shielded_rl({"tasks": {"des_small_factory": task, "fingers": fingers}})
    lines = text.splitlines()
    assert lines[2] == ("| Small Factory (DES) | shielded | 30 | 94.00 | 94.0% (95% by 20) | 100% | **0** | 0 | "
                        "1,000 |")
    assert lines[3] == "| Small Factory (DES) | unshielded | 30 | 99.00 | 99.0% (95% by 30) | 100% | 12 | 0 | 1,000 |"
    assert lines[4] == "| fingers | shielded | 9 | 2.00 | – | 85% (80% by 9) | **0** | 0 | 1,000 |"
    assert lines[5] == "| fingers | shaped | 5 | 1.50 | – | 90% (80% by 5) | **0** | 0 | 1,000 |"
    assert lines[6] == "| fingers | unshielded | 5 | -1.00 | – | 10% (80% not reached) | 3 | 7 | 1,000 |"
    assert "optimum 100.00 per 50-step episode" in text and "7 states" in text
    assert "fingers: the scripted policy's success 90%" in text
    fingers["random_policy"] = {"n_envs": 8, "steps": 40,
                                "shielded": {"envs_failed": 2, "violations": 0,
                                             "physical_failures": {"dropped": 3, "collision": 0}},
                                "unshielded": {"envs_failed": 5, "violations": 1200,
                                               "physical_failures": {"dropped": 6, "collision": 1}}}
    text = readme_tables.shielded_rl({"tasks": {"fingers": fingers}})
    assert ("a uniformly random allowed command at every step (8 envs × 40 steps) fails physically in 2 envs "
            "shielded (dropped 3, collision 0; 0 violations) and 5 unshielded (dropped 6, collision 1; 1,200 "
            "violations)") in text
    task["shielded"] = [row(10, 50.0, 0)]
    assert "(95% not reached)" in readme_tables.shielded_rl({"tasks": {"des_small_factory": task}})


def _arm(reached, violations, envs_violating, envs_failed, mismatches, detections):
    return {"reached": reached, "violations": violations, "envs_violating": envs_violating,
            "envs_failed": envs_failed, "mismatches": mismatches, "detections": detections}


def test_fingers_agents_block_has_one_row_per_n_with_both_arms():
    data = {"envs": 128, "steps": 400, "epsilon": 0.3, "machine": {"cpu": "X", "cores": 2},
            "runs": [{"agents": 3, "controlled_states": 29106,
                      "supervised": _arm(1.0, 0, 0, 0, 0, 1621), "unsupervised": _arm(0.07, 372, 128, 102, 2, 4000)},
                     {"agents": 8, "controlled_states": 6003628470,
                      "supervised": _arm(0.5, 0, 0, 1, 3, 2816), "unsupervised": _arm(0.914, 9, 8, 3, 0, 3000)}]}
    text = readme_tables.fingers_agents(data)
    rows = [ln for ln in text.splitlines() if ln.startswith("| 3 ") or ln.startswith("| 8 ")]
    assert rows == ["| 3 | 29,106 | 100.0% (7.0%) | **0** (128) | **0** | 102 (80%) | 0 / 1,621 |",
                    "| 8 | 6,003,628,470 | 50.0% (91.4%) | **0** (8) | **1** | 3 (2%) | 3 / 2,816 |"]
    assert "128 environments × 400 steps" in text


def _spec(violating, failed, consequence):
    return {"unsupervised_envs_violating": violating, "unsupervised_envs_failed_within_k": failed,
            "physical_consequence": consequence}


def test_demo_block_shows_failures_and_what_each_specification_buys():
    warm = {"n_envs": 100, "steps": 400, "supervised_violations": 0, "unsupervised_violations": 50,
            "unsupervised_envs_violating": 40, "success_rate": 1.0, "unsupervised_success_rate": 0.3,
            "envs_failed": 0, "unsupervised_envs_failed": 25, "physical_failures": {"dropped": 0, "collision": 0},
            "unsupervised_physical_failures": {"dropped": 30, "collision": 2}, "completed_rate": 0.9,
            "unsupervised_completed_rate": 0.2, "model_mismatches": 0, "detections": 10,
            "mismatch_rate": 0.0, "unsupervised_model_mismatches": 0, "unsupervised_detections": 20,
            "unsupervised_mismatch_rate": 0.0, "devices": 2, "env_steps_per_second": 1.0,
            "unsupervised_env_steps_per_second": 1.0, "compile_seconds": 1.0, "failure_window": 200,
            "per_spec": {"A": _spec(40, 25, True), "B": _spec(10, 0, False), "C": _spec(0, 0, None)}}
    data = {"machine": {"cpu": "X", "cores": 2},
            "runs": {"warm": {"command": "bash scripts/demo.sh --json x", "wall_seconds": 30.0, "summary": warm}}}
    lines = readme_tables.demo(data, None).splitlines()
    assert "| envs with a physical failure | **0** | 25 (25.0%) |" in lines
    assert "| … dropped | 0 | 30 |" in lines and "| … collision | 0 | 2 |" in lines
    assert "| A | 40 | 25 |" in lines
    assert "| B | 10 | 0: none measured |" in lines
    assert "| C | 0 | – (not violated) |" in lines


def test_demo_block_takes_the_scenarios_words_and_counts_supervised_violations():
    warm = {"n_envs": 10, "steps": 400, "supervised_violations": 3, "unsupervised_violations": 50,
            "unsupervised_envs_violating": 4, "success_rate": 0.9, "unsupervised_success_rate": 0.1,
            "envs_failed": 0, "unsupervised_envs_failed": 5, "physical_failures": {"lost": 0},
            "unsupervised_physical_failures": {"lost": 7}, "completed_rate": 0.8, "unsupervised_completed_rate": 0.1,
            "model_mismatches": 0, "detections": 10, "mismatch_rate": 0.0, "unsupervised_model_mismatches": 0,
            "unsupervised_detections": 20, "unsupervised_mismatch_rate": 0.0, "devices": 2,
            "env_steps_per_second": 1.0, "unsupervised_env_steps_per_second": 1.0, "compile_seconds": 1.0,
            "failure_window": 50, "per_spec": {}}
    data = {"command": "python benchmarks/demo.py --scenario fixture", "machine": {"cpu": "X", "cores": 2},
            "runs": {"warm": {"command": "bash scripts/demo.sh --scenario fixture --json x", "wall_seconds": 3.0,
                              "summary": warm}}}
    text = readme_tables.demo(data, None, "fixture_demo.json", "job held in tolerance to its end", "done (held)")
    lines = text.splitlines()
    assert "| job held in tolerance to its end | **90.0%** | 10.0% |" in lines
    assert "| done (held) | 80.0% | 10.0% |" in lines
    assert "`benchmarks/results/fixture_demo.json` (`python benchmarks/demo.py --scenario fixture`" in text
    assert "(supervised: 3 violations)" in text


def test_fixture_block_lists_sizes_to_the_cap_and_both_arms_per_clamp_count():
    arm = lambda held, v, failed, oot, lost: {  # noqa: E731
        "reached": held, "violations": v, "envs_failed": failed, "mismatches": 1, "detections": 2000,
        "physical_failures": {"out_of_tolerance": oot, "lost": lost}, "max_deviation_mm": 0.25,
        "env_steps_per_second": 30000.0}
    data = {"command": "python benchmarks/fixture.py", "cap": 60.0, "epsilon": 0.3,
            "machine": {"cpu": "X", "cores": 2},
            "sizes": [{"clamps": 1, "components": 12, "events": 30,
                       "symbolic": {"status": "ok", "seconds": 0.02, "controlled_states": 7008},
                       "explicit": {"status": "ok", "seconds": 0.6, "controlled_states": 7008}},
                      {"clamps": 30, "components": 41, "events": 200,
                       "symbolic": {"status": "over the cap", "seconds": 61.0}}],
            "rollouts": [{"clamps": 2, "envs": 4096, "steps": 400, "supervised": arm(0.995, 0, 0, 0, 0),
                          "unsupervised": arm(0.116, 5000, 3645, 4000, 1700)}]}
    lines = readme_tables.fixture(data).splitlines()
    assert "| 1 | 12 | 30 | 7,008 | 0.02 | 0.60 |" in lines
    assert "| 30 | 41 | 200 | — | > 60 | — |" in lines
    assert ("| 2 | 99.5% (11.6%) | **0** (5,000) | **0** (3,645) | 0 / 0 (4000 / 1700) | 0.25 (0.25) | 1 / 2,000 | "
            "30,000 |") in lines


def test_scenario_block_takes_the_size_key_and_the_failure_kinds_of_its_results():
    arm = lambda ok, v, failed, jam, out: {  # noqa: E731
        "reached": ok, "violations": v, "envs_failed": failed, "mismatches": 3, "detections": 1500,
        "physical_failures": {"jam": jam, "ejected": out}, "env_steps_per_second": 21000.0}
    data = {"command": "python benchmarks/part_feeder.py", "cap": 60.0, "epsilon": 0.2,
            "machine": {"cpu": "X", "cores": 2},
            "sizes": [{"fences": 3, "components": 9, "events": 40,
                       "symbolic": {"status": "ok", "seconds": 0.5, "controlled_states": 1234}}],
            "rollouts": [{"fences": 3, "envs": 2048, "steps": 500, "supervised": arm(0.95, 0, 0, 0, 0),
                          "unsupervised": arm(0.4, 900, 700, 600, 150)}]}
    lines = readme_tables.scenario(data, None, "part_feeder", "fences", "fences N", "parts oriented").splitlines()
    assert lines[0].startswith("From `benchmarks/results/part_feeder.json` (`python benchmarks/part_feeder.py`")
    assert "| 3 | 9 | 40 | 1,234 | 0.50 | — |" in lines
    assert "| N | parts oriented | violations | envs failed | failures (jam / ejected) | mismatches / detections | "\
           "supervised env-steps/s |" in lines
    assert "| 3 | 95.0% (40.0%) | **0** (900) | **0** (700) | 0 / 0 (600 / 150) | 3 / 1,500 | 21,000 |" in lines


def test_documents_are_the_readme_and_the_docs_pages():
    docs = readme_tables.documents()
    assert docs[0] == readme_tables.README
    assert readme_tables.ROOT / "docs" / "fixture.md" in docs and all(p.suffix == ".md" for p in docs)


def test_scenario_summary_has_a_row_per_scenario_with_results_from_either_record():
    machine = {"cpu": "X", "cores": 2}
    demo = {"machine": machine, "runs": {"warm": {"summary": {
        "agents": 4, "n_envs": 1024, "steps": 400, "success_rate": 1.0, "unsupervised_success_rate": 0.25,
        "supervised_violations": 0, "unsupervised_violations": 1200, "envs_failed": 0,
        "unsupervised_envs_failed": 512, "env_steps_per_second": 60000.0}}}}
    arm = lambda ok, v, f: {"reached": ok, "violations": v, "envs_failed": f, "env_steps_per_second": 9000.0}  # noqa
    transport = {"machine": machine, "rollouts": [{"robots": 3, "envs": 2048, "steps": 500,
                                                   "supervised": arm(0.93, 0, 0), "unsupervised": arm(0.5, 77, 1024)}]}
    lines = readme_tables.scenarios({"demo.json": demo, "transport.json": transport}).splitlines()
    rows = [line for line in lines if line.startswith("| fingers") or line.startswith("| transport")]
    assert rows == [
        "| fingers | N = 4 fingers | 1,024 × 400 | orientation reached: **100.0%** (25.0%) | **0** (1,200) | "
        "**0** (512 = 50%) | 60,000 | `demo.json` |",
        "| transport | N = 3 robots | 2,048 × 500 | object at the goal: **93.0%** (50.0%) | **0** (77) | "
        "**0** (1,024 = 50%) | 9,000 | `transport.json` |"]
    assert "`benchmarks/results/demo.json` (" in lines[-1] and "`benchmarks/results/transport.json` (" in lines[-1]


def test_lut_and_planners_blocks_read_their_records():
    machine = {"cpu": "X", "cores": 2}
    lut = {"command": "python benchmarks/lut.py", "machine": machine, "envs": 64, "device": "cpu:cpu",
           "cases": [{"model": "m4", "engine": "explicit", "form": "dense", "components_read": 8, "components": 13,
                      "care": "controlled", "controlled_states": 277830, "table_bytes": 72628,
                      "lookups_per_s": 3.6e8, "evals_per_s": 2.0e7, "closed_loop_steps_per_s": 1.1e6},
                     {"model": "m4", "engine": "symbolic", "form": "nodes", "nodes": 8, "depth": 3,
                      "care": "controlled", "controlled_states": 277830, "table_bytes": 316,
                      "lookups_per_s": 5.8e7, "evals_per_s": 3.2e6, "closed_loop_steps_per_s": 1.3e6}]}
    lines = readme_tables.lut(lut).splitlines()
    assert "| m4 | explicit | dense (8 of 13 components read) | controlled | 277830 | 72,628 | 3.60e+08 | " \
           "2.00e+07 | 1.10e+06 |" in lines
    assert "| m4 | symbolic | nodes (8 nodes, depth 3) | controlled | 277830 | 316 | 5.80e+07 | 3.20e+06 | " \
           "1.30e+06 |" in lines
    planners = {"command": "python benchmarks/planners.py", "machine": machine,
                "3r_planner": {"plan_time_s": 4.4, "ms_per_expansion": 0.63, "expanded": 6934, "segments": 5,
                               "time_scaling_wall_s_incl_compile": 9.4, "time_scaling_max_torque_ratio": 1.067},
                "3r_planner_unbatched": {"plan_time_s": 15.1},
                "one_joint_jax-exact": {"nit": 20, "nfev": 20, "time_s": 0.45},
                "one_joint_finite-difference": {"nit": 21, "nfev": 149, "time_s": 0.76}}
    text = readme_tables.planners(planners)
    assert "3R best-first planner 4.4 s (0.63 ms per expansion, 6,934 expansions, 5 segments; one node per step: " \
           "15.1 s)" in text
    assert "exact JAX gradients 20 iterations / 20 evaluations / 0.45 s" in text and "149 evaluations" in text
