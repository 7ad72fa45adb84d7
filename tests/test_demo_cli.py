"""``symsup demo`` as a user meets it: bad numbers are usage errors (exit 2, stated in --help), a batch or a step
count the devices cannot split is adapted, bad output paths fail before any work, results go to stdout and
everything else to stderr, and the JSON's timings are the printed ones.

One real simulation (three fingers, 1 environment on 2 XLA devices, 12 steps: padded to 2, 6 segments; the GIF's
two pairs of panels shrink to the one environment) is shared by the tests that need one (module-scoped fixture,
one child process of the ``symsup`` script). Beyond the scene's eight fingers the demo only synthesizes, and says
so (a child process: symsup imports no jaxsim then)."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from symsup.cli import main


def _symsup() -> list[str]:
    script = Path(sys.executable).with_name("symsup")
    return [str(script)] if script.exists() else [sys.executable, "-m", "symsup"]


# --- 1. numbers: validated in the parser, constraints in --help, the rest adapted -------------------------------

@pytest.mark.parametrize("argv, option", [
    (["--envs", "0"], "--envs"), (["--envs", "-3"], "--envs"), (["--envs", "x"], "--envs"),
    (["--steps", "0"], "--steps"), (["--agents", "0"], "--agents"), (["--agents", "2"], "--agents"),
    (["--seed", str(2 ** 64)], "--seed"), (["--scenario", "cartpole"], "--scenario"),
])
def test_bad_numbers_are_usage_errors(capsys, argv, option):
    with pytest.raises(SystemExit) as exc:
        main(["demo", "--no-sim", *argv])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert err.strip().splitlines()[-1].startswith(f"symsup demo: error: argument {option}")
    assert "Traceback" not in err


def test_help_states_the_constraints(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["demo", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert exc.value.code == 0
    assert "manipulating agents, N ≥ 3 (N = 3 … 8 simulated, other N synthesis only" in text
    assert "--scenario {fingers,fixture,part_feeder,transport}" in text
    assert "lifting and turning a square under gravity" in text
    assert "the fixture's clamps, C ≥ 1 (C = 2 … 4 simulated, other C synthesis only" in text
    assert "simulated environments, N ≥ 1" in text and "padded up to a multiple of the XLA device count" in text
    assert "per rollout, N ≥ 1" in text and "largest divisor of N that is ≤ 8" in text


def test_segments_and_padding_fit_any_steps_and_batch():
    from jaxsim.manipulation.demo import segment_count
    from jaxsim.rollout import padded_batch
    assert [segment_count(s, 8) for s in (400, 10, 12, 7, 13, 1, 3)] == [8, 5, 6, 7, 1, 1, 3]
    assert padded_batch(3, 2, 1024) == 4 and padded_batch(1024, 2, 1024) == 1024
    assert padded_batch(1, 16, 1024) == 16
    assert padded_batch(3000, 2, 1024) == 4096       # per device: ≤ chunk or a multiple of it


def test_other_agent_counts_synthesize(capsys):
    assert main(["demo", "--no-sim", "--agents", "3"]) == 0
    assert "supC for the 3-agent manipulation example" in " ".join(capsys.readouterr().out.split())


def test_the_synthesized_model_is_the_simulated_scenarios(capsys, tmp_path):
    """The CLI synthesizes the fingers scenario's model: the seed's specifications and LIFT_HOLD."""
    out = tmp_path / "s.json"
    assert main(["demo", "--no-sim", "--agents", "3", "--json", str(out)]) == 0
    s = json.loads(out.read_text())
    assert s["specifications"] == ["ORDER_1", "ORDER_2", "RELOC_3", "ADJUST", "ROTATE_FC", "LIFT_HOLD"]
    assert s["scenario"] == "fingers" and s["agents"] == 3 and "simulation" not in s


def test_more_than_eight_agents_synthesize_only_and_say_so(tmp_path):
    """--agents 9 without --no-sim: synthesis, a one-line note on stderr, the reason in the JSON, no jaxsim."""
    out = tmp_path / "s.json"
    code = ("import sys; from symsup.cli import main; rc = main(['demo', '--agents', '9', '--json', sys.argv[1], "
            "'--out-dir', sys.argv[2]]); print('jaxsim imported' if 'jaxsim' in sys.modules else 'no jaxsim'); "
            "sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code, str(out), str(tmp_path / "figs")], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    notes = [ln for ln in r.stderr.splitlines() if "simulation skipped" in ln]
    assert notes == ["note: simulation skipped: the fingers scene has at most 8 fingers, not 9 (synthesis only)"]
    assert r.stdout.strip().splitlines()[-1] == "no jaxsim"
    s = json.loads(out.read_text())
    assert s["simulation"] == "at most 8 fingers" and s["agents"] == 9 and s["controlled_states"] > 0
    assert "n_envs" not in s and not (tmp_path / "figs").exists()


OVERSIZE = [  # scenario, size option, a size beyond the scene, the note's bound, summary agents, a specification
    ("fixture", "--clamps", 5, "at most 4 clamps", 8, "SEATED"),
    ("part_feeder", "--fences", 4, "at most 3 fences", 4, "SWEEP_3"),
    ("transport", "--robots", 7, "at most 6 robots", 7, "QUORUM"),
]


@pytest.mark.parametrize("scenario, option, size, bound, agents, spec", OVERSIZE, ids=[o[0] for o in OVERSIZE])
def test_scenario_models_beyond_the_scene_only_synthesize(tmp_path, scenario, option, size, bound, agents, spec):
    """--scenario NAME with a size the scene does not simulate: the scenario's model (its specifications, agents,
    supC of the library's problem), synthesis only with a one-line note, no jaxsim imported."""
    import importlib

    import symsup
    from symsup.demo import SCENARIOS

    out = tmp_path / "s.json"
    code = (f"import sys; from symsup.cli import main; rc = main(['demo', '--scenario', '{scenario}', '{option}', "
            f"'{size}', '--json', sys.argv[1], '--out-dir', sys.argv[2]]); "
            "print('jaxsim imported' if 'jaxsim' in sys.modules else 'no jaxsim'); sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code, str(out), str(tmp_path / "figs")], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    notes = [ln for ln in r.stderr.splitlines() if "simulation skipped" in ln]
    assert notes == [f"note: simulation skipped: the {scenario} scene has {bound}, not {size} (synthesis only)"]
    assert r.stdout.strip().splitlines()[-1] == "no jaxsim"
    assert SCENARIOS[scenario].title.format(n=size) in " ".join(r.stdout.split())
    s = json.loads(out.read_text())
    module, name = SCENARIOS[scenario].problem.split(":")
    problem = getattr(importlib.import_module(module), name)(size)
    assert s["scenario"] == scenario and s["agents"] == agents and s["simulation"] == bound
    assert s["specifications"] == [a.name for a in problem.specs] and spec in s["specifications"]
    assert s["controlled_states"] == symsup.synthesize(problem).controlled_states
    assert not (tmp_path / "figs").exists()


# --- 2. output paths checked before any work; the JSON written atomically ---------------------------------------

def _bad_paths(tmp_path: Path) -> dict[str, tuple[list[str], str]]:
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    t = str(tmp_path)
    return {"json_dir_missing": (["--json", f"{t}/missing/s.json"], f"{t}/missing/s.json"),
            "json_is_a_dir": (["--json", f"{t}/adir"], f"{t}/adir"),
            "json_under_a_file": (["--json", f"{t}/afile/s.json"], f"{t}/afile/s.json"),
            "out_dir_is_a_file": (["--out-dir", f"{t}/afile"], f"{t}/afile"),
            "out_dir_under_a_file": (["--out-dir", f"{t}/afile/sub/figs"], f"{t}/afile/sub/figs")}


@pytest.mark.parametrize("case", ["json_dir_missing", "json_is_a_dir", "json_under_a_file", "out_dir_is_a_file",
                                  "out_dir_under_a_file"])
def test_bad_output_paths_fail_before_any_work(capsys, monkeypatch, tmp_path, case):
    import symsup.demo

    def boom(*a, **k):
        raise AssertionError("synthesized before checking the outputs")
    monkeypatch.setattr(symsup.demo, "synthesize", boom)
    argv, path = _bad_paths(tmp_path)[case]
    assert main(["demo", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and path in err[0], err


@pytest.mark.parametrize("option, target", [("--json", "/proc/self/s.json"), ("--out-dir", "/proc/self/figs")])
def test_unwritable_directory_fails_before_any_work(capsys, monkeypatch, option, target):
    """/proc/self takes no new files, even for root (who writes through permission bits)."""
    import symsup.demo
    monkeypatch.setattr(symsup.demo, "synthesize", lambda *a, **k: pytest.fail("synthesized"))
    assert main(["demo", option, target]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and target in err[0] and "cannot" in err[0]


def test_out_dir_is_not_checked_without_a_simulation(capsys, tmp_path):
    (tmp_path / "afile").write_text("x")
    out_json = tmp_path / "s.json"
    assert main(["demo", "--no-sim", "--out-dir", str(tmp_path / "afile"), "--json", str(out_json)]) == 0
    assert json.loads(out_json.read_text())["controlled_states"] > 0


def test_run_demo_checks_its_json_path_first(tmp_path):
    from jaxsim.manipulation.demo import run_demo
    from symsup.errors import InputError
    with pytest.raises(InputError, match="is a directory"):
        run_demo(n_envs=1, steps=1, json_path=str(tmp_path), plot_dir=None, quiet=True)


def test_run_demo_json_is_written_atomically(tmp_path):
    from jaxsim.manipulation.demo import write_json
    path = tmp_path / "s.json"
    path.write_text("old\n")
    with pytest.raises(TypeError):                      # not serialisable: the old file stays whole
        write_json(str(path), {("not", "a", "str", "key"): 1})
    assert path.read_text() == "old\n" and os.listdir(tmp_path) == ["s.json"]
    write_json(str(path), {"a": 1, "p": tmp_path})
    assert json.loads(path.read_text()) == {"a": 1, "p": str(tmp_path)} and os.listdir(tmp_path) == ["s.json"]


# --- 3. streams ---------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("module", ["jaxsim.rollout", "jaxsim.shield", "jaxsim.des.env",
                                    "jaxsim.manipulation.brax_env", "jaxsim.manipulation.env"])
def test_mujoco_warp_import_noise_is_dropped(module):
    """Importing a module that imports Brax (and so mujoco.mjx) first prints nothing on stdout."""
    r = subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout == ""


# --- the shared simulated run -------------------------------------------------------------------------------------

DEMO_KEYS = ("agents", "controlled_states", "controlled_transitions", "n_envs", "steps", "seed", "epsilon",
             "machine", "table_bytes", "guide_bytes", "table_form", "env_steps_per_second",
             "unsupervised_env_steps_per_second", "supervised_violations", "unsupervised_violations",
             "supervised_envs_violating", "unsupervised_envs_violating", "success_rate",
             "unsupervised_success_rate", "model_mismatches", "unsupervised_model_mismatches", "detections",
             "unsupervised_detections", "mismatch_rate", "unsupervised_mismatch_rate", "resynchronised",
             "unsupervised_resynchronised", "guided_commands", "supervised_env_steps", "blocked",
             "unsupervised_blocked", "completed_rate", "unsupervised_completed_rate", "device", "devices",
             "plots", "wall_seconds", "envs_failed", "unsupervised_envs_failed", "physical_failures",
             "unsupervised_physical_failures", "per_spec", "failure_window", "scenario")
"""The summary keys every scenario's demo writes (the fingers' set)."""

@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("demo")
    env = dict(os.environ, SYMSUP_CACHE_DIR=str(tmp / "cache"),
               XLA_FLAGS="--xla_force_host_platform_device_count=2")
    out_json, out_dir = tmp / "s.json", tmp / "out" / "figs"     # out/figs: created by the demo
    r = subprocess.run([*_symsup(), "demo", "--agents", "3", "--envs", "1", "--steps", "12", "--json", str(out_json),
                        "--out-dir", str(out_dir)], capture_output=True, text=True, env=env, timeout=560)
    assert r.returncode == 0, r.stderr[-3000:]
    return r, json.loads(out_json.read_text()), out_dir


def test_simulation_pads_the_batch_and_splits_any_step_count(simulated):
    r, s, _ = simulated
    assert "simulating 2 environments for the 1 requested" in " ".join(r.stderr.split())
    assert s["n_envs"] == 1 and s["simulated_envs"] == 2 and s["devices"] == 2
    assert s["steps"] == 12 and s["segments"] == 6 and s["supervised_env_steps"] == 1 * 12
    assert s["supervised_violations"] == 0


def test_simulation_results_on_stdout_the_rest_on_stderr(simulated):
    r, s, out_dir = simulated
    assert "Failed to import" not in r.stdout
    out, err = " ".join(r.stdout.split()), " ".join(r.stderr.split())
    for title in ("supC for the 3-agent manipulation example", "3-finger lift-and-turn: supervised vs unsupervised",
                  "per specification: violations (unsupervised)",
                  "supervised env-steps/s on 1 envs"):
        assert title in out and title not in err, title
    names = {"manipulation_orientation.png", "manipulation_rates.png", "manipulation.gif"}
    assert {os.path.basename(p) for p in s["plots"]} == names
    for p in s["plots"]:
        assert Path(p).parent == out_dir and Path(p).is_file() and f"wrote {p}" in r.stderr.splitlines()
    assert f"summary written to {out_dir.parent.parent / 's.json'}" in r.stderr.splitlines()


def test_simulation_json_timings_are_the_printed_ones(simulated):
    r, s, _ = simulated
    printed = re.search(r"synthesis_seconds\s*│\s*([0-9.]+)", r.stdout)
    assert printed and float(printed.group(1)) == s["synthesis_seconds"]
    assert s["tables_seconds"] > 0 and s["compile_seconds"] > 0
    for key in DEMO_KEYS:
        assert key in s, key
    assert s["wall_seconds"] >= s["compile_seconds"]
    assert list(s["per_spec"]) == ["ORDER_1", "ORDER_2", "RELOC_3", "ADJUST", "ROTATE_FC", "LIFT_HOLD"]
    assert all(row["supervised_violations"] == 0 for row in s["per_spec"].values())


def test_simulation_json_counts_the_physical_failures(simulated):
    """Three fingers are simulated; the summary's failure keys are there with their types (a 12-step run: the
    counts themselves are the physics', checked for consistency only)."""
    from jaxsim.manipulation.failures import KINDS

    _, s, _ = simulated
    assert s["agents"] == 3 and s["scenario"] == "fingers" and "simulation" not in s
    assert type(s["failure_window"]) is int and s["failure_window"] > 0
    for key in ("envs_failed", "unsupervised_envs_failed"):
        assert type(s[key]) is int and 0 <= s[key] <= s["n_envs"], key
    for key, envs in (("physical_failures", "envs_failed"), ("unsupervised_physical_failures",
                                                             "unsupervised_envs_failed")):
        assert list(s[key]) == list(KINDS) == ["dropped", "force_over_limit", "collision"], key
        assert all(type(v) is int and v >= 0 for v in s[key].values()), key
        assert (sum(s[key].values()) > 0) == (s[envs] > 0), key
    assert type(s["guide_bytes"]) is int and s["guide_bytes"] > 0        # three fingers: the guide is listed
    for name, row in s["per_spec"].items():
        for key in ("unsupervised_failures_within_k", "unsupervised_envs_failed_within_k",
                    "supervised_failures_within_k", "supervised_violations", "supervised_envs_violating",
                    "unsupervised_violations", "unsupervised_envs_violating"):
            assert type(row[key]) is int and row[key] >= 0, (name, key)
        assert row["physical_consequence"] in (True, False, None), name
        assert (row["physical_consequence"] is None) == (row["unsupervised_envs_violating"] == 0), name
        assert row["unsupervised_envs_failed_within_k"] <= s["unsupervised_envs_failed"], name


def test_simulation_gif_pairs_the_failing_env_with_its_twin(simulated):
    """One environment: one row, unsupervised beside supervised, as wide as two panels."""
    from PIL import Image, ImageDraw

    from jaxsim.manipulation import demo, detect
    from symsup.examples.bundled import load_manipulation

    _, s, out_dir = simulated
    draw, font = ImageDraw.Draw(Image.new("RGB", (1, 1))), demo.label_font()
    names = tuple(e.name for e in load_manipulation(3, lift_hold=True).events) + detect.channels(3)
    lay = demo.panel_layout(draw, font, names)
    top = 2 * lay.margin + len(demo.title_lines(draw, font, 2 * lay.width, lay.margin)) * lay.line
    gif = Image.open(out_dir / "manipulation.gif")
    assert gif.size == (2 * lay.width, top + lay.height) and gif.n_frames == 3        # steps 0, 8, 11


SIMULATED = [  # scenario, size option and value, figures written
    ("fixture", "--clamps", 2, {"fixture_deviation.png", "fixture.gif"}),
    ("part_feeder", "--fences", 2, {"part_feeder_exit.png", "part_feeder.gif"}),
    ("transport", "--robots", 3, {"transport_heading.png", "transport.gif"}),
]


@pytest.mark.parametrize("scenario, option, size, figures", SIMULATED, ids=[s[0] for s in SIMULATED])
def test_every_scenario_demo_writes_the_fingers_keys(tmp_path, scenario, option, size, figures):
    """``symsup demo --scenario NAME``: a short simulated run writes the same summary keys as the fingers' demo,
    its figures, and no supervised violation."""
    env = dict(os.environ, SYMSUP_CACHE_DIR=str(tmp_path / "cache"),
               XLA_FLAGS="--xla_force_host_platform_device_count=2")
    out_json, out_dir = tmp_path / "s.json", tmp_path / "figs"
    r = subprocess.run([*_symsup(), "demo", "--scenario", scenario, option, str(size), "--envs", "2", "--steps",
                        "16", "--json", str(out_json), "--out-dir", str(out_dir)], capture_output=True, text=True,
                       env=env, timeout=560)
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.loads(out_json.read_text())
    missing = [k for k in DEMO_KEYS if k not in s]
    assert not missing and s["scenario"] == scenario and s[option[2:]] == size
    assert s["supervised_violations"] == 0 and s["steps"] == 16 and s["supervised_env_steps"] == 2 * 16
    assert {os.path.basename(p) for p in s["plots"]} == figures and all(Path(p).is_file() for p in s["plots"])
    assert "supervised vs unsupervised (2 envs" in " ".join(r.stdout.split())
