"""The command line: JSON contract, output files, exit statuses, clean errors."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from symsup.cli import main
from symsup.examples.textbook import small_factory
from symsup.io.gen import read_gen, write_gen

sys.path.insert(0, str(Path(__file__).parent / "engines"))  # the suite's engine list, under --import-mode=importlib
from engines import ENGINES, Engine  # noqa: E402


def engine_flags(engine: Engine) -> list[str]:
    """An engine of tests/engines/engines.py as command-line flags: --method and its options (--backend ...)."""
    return ["--method", engine.method, *(x for k, v in engine.options.items()
                                         for x in (f"--{k.replace('_', '-')}", str(v)))]


@pytest.fixture
def factory_files(tmp_path):
    p = small_factory()
    plants, specs = [], []
    for a in p.plants:
        write_gen(a, tmp_path / f"{a.name}.gen")
        plants.append(str(tmp_path / f"{a.name}.gen"))
    for a in p.specs:
        write_gen(a, tmp_path / f"{a.name}.gen")
        specs.append(str(tmp_path / f"{a.name}.gen"))
    return plants, specs


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_synth_json_and_output_file(capsys, factory_files, tmp_path):
    plants, specs = factory_files
    out_file = tmp_path / "sup.gen"
    code, out, _ = run(capsys, "synth", "--plant", *plants, "--spec", *specs, "--method", "explicit", "--json",
                       "-o", str(out_file))
    assert code == 0
    result = json.loads(out.strip().splitlines()[-1])
    assert result["method"] == "explicit" and result["plant_states"] == 9
    assert (result["controlled_states"], result["controlled_transitions"]) == (12, 24)
    assert result["empty"] is False and result["seconds"] >= 0
    s = read_gen(out_file)
    assert s.num_states == 12 and s.num_transitions == 24 and s.controllable == {"a1", "a2", "m1", "m2"}


def test_bad_input_exit_2_names_file_and_line(capsys, tmp_path, factory_files):
    bad = tmp_path / "bad.gen"
    bad.write_text("<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n<TransRel>\nx a y\n"
                   "</TransRel>\n<InitStates> x </InitStates>\n</Generator>\n")
    code, out, err = run(capsys, "synth", "--plant", str(bad), "--method", "explicit")
    assert code == 2 and f"{bad}:5: undeclared state 'y'" in err and "Traceback" not in err


def test_existing_output_survives_a_failed_run(capsys, tmp_path):
    target = tmp_path / "sup.gen"
    target.write_text("old")
    code, _, _ = run(capsys, "synth", "--plant", str(tmp_path / "missing.gen"), "-o", str(target))
    assert code == 2 and target.read_text() == "old"


def test_dot_of_supervisor(capsys, factory_files, tmp_path):
    plants, specs = factory_files
    code, out, _ = run(capsys, "dot", "--plant", *plants, "--spec", *specs)
    assert code == 0 and out.startswith("digraph") and out.count("doublecircle") >= 1
    assert "color=red" in out  # Ψ's disablements are drawn
    code, out, _ = run(capsys, "dot", plants[0])
    assert code == 0 and "style=dashed" in out  # uncontrollable events dashed


def test_module_entry_point_and_usage_error(factory_files):
    plants, _ = factory_files
    r = subprocess.run([sys.executable, "-m", "symsup", "synth", "--plant", plants[0], "--method", "explicit",
                        "--json"], capture_output=True, text=True)
    assert r.returncode == 0 and json.loads(r.stdout)["controlled_states"] == 3
    r = subprocess.run([sys.executable, "-m", "symsup", "synth", "--method", "nope"], capture_output=True,
                       text=True)
    assert r.returncode == 2


def test_demo_synthesis_only(capsys, tmp_path):
    out_json = tmp_path / "demo.json"
    code, out, _ = run(capsys, "demo", "--method", "explicit", "--no-sim", "--json", str(out_json))
    summary = json.loads(out_json.read_text())
    assert code == 0 and summary["controlled_states"] > 0 and not summary["empty"]
    assert "rotate" in out  # Ψ disables rotate somewhere: it is only legal in force closure


def test_demo_uses_one_xla_device_per_core_unless_told_otherwise():
    code = ("import os, sys, symsup.demo as d; d.host_devices(); "
            "print(os.environ.get('XLA_FLAGS', ''), os.cpu_count(), 'jax' in sys.modules)")
    env = {k: v for k, v in __import__("os").environ.items() if k != "XLA_FLAGS"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env).stdout.split()
    assert out[0] == f"--xla_force_host_platform_device_count={out[1]}" and out[2] == "False"
    env["XLA_FLAGS"] = "--xla_force_host_platform_device_count=3"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env).stdout.split()
    assert out[0] == "--xla_force_host_platform_device_count=3"


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_demo_simulates_and_reports(tmp_path):
    """The whole command on a small batch: the JSON keeps its keys, supervision has no violation, the plots and
    the GIF are written, and the cache is filled."""
    import os
    out_json = tmp_path / "demo.json"
    env = dict(os.environ, SYMSUP_CACHE_DIR=str(tmp_path / "cache"))
    r = subprocess.run([sys.executable, "-m", "symsup", "demo", "--envs", "8", "--steps", "80", "--json",
                        str(out_json), "--out-dir", str(tmp_path / "out")], capture_output=True, text=True,
                       env=env, timeout=880)
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.loads(out_json.read_text())
    for key in ("supervised_violations", "unsupervised_violations", "success_rate", "unsupervised_success_rate",
                "model_mismatches", "mismatch_rate", "env_steps_per_second", "wall_seconds", "compile_seconds"):
        assert key in s, key
    assert s["supervised_violations"] == 0 and s["supervised_env_steps"] == 8 * 80
    assert s["devices"] == os.cpu_count()                    # sharded over one XLA device per core
    assert s["wall_seconds"] >= s["compile_seconds"] > 0
    assert s["machine"]["commit"] and s["machine"]["versions"]["jax"]
    assert {os.path.basename(x) for x in s["plots"]} == {"manipulation_orientation.png", "manipulation_rates.png",
                                                         "manipulation.gif"}
    assert os.listdir(tmp_path / "cache" / "jax") and os.listdir(tmp_path / "cache" / "guides")


def test_version(capsys):
    import symsup
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"symsup {symsup.__version__}"


def test_synth_help_shows_defaults_and_choices(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["synth", "--help"])
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert exc.value.code == 0
    assert "(default: saturation)" in out and "{chaining,saturation}" in out
    assert "{model,force,cuthill-mckee,clustered,sloan,sorted,dcsh,slidwin,escet}" in out and "(default: force)" in out
    assert "{cudd,autoref}" in out and "(default: symbolic)" in out
    assert "--fixpoint-order" in out and "(default: reach-ctrl-nb-reach)" in out


def test_fixpoint_order_without_reach_counts_every_fixpoint_state(tmp_path, capsys):
    """--fixpoint-order ctrl-nb (ESCET's default: no forward reachability) reports the whole supC fixpoint:
    at least the reachable count, with reachable=false; the default reports the reachable states only."""
    problem = small_factory()
    files = []
    for a in problem.plants + problem.specs:
        path = tmp_path / f"{a.name}.gen"
        write_gen(a, path)
        files.append(str(path))
    n = len(problem.plants)
    results = {}
    for order in ("reach-ctrl-nb-reach", "ctrl-nb"):
        assert main(["synth", "--plant", *files[:n], "--spec", *files[n:], "--json", "-q",
                     "--fixpoint-order", order]) == 0
        results[order] = json.loads(capsys.readouterr().out)
    reach, whole = results["reach-ctrl-nb-reach"], results["ctrl-nb"]
    assert reach["reachable"] is True and whole["reachable"] is False
    assert reach["controlled_states"] == 12 and whole["controlled_states"] > 12


def test_bad_order_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["synth", "--order", "nope"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "argument --order: invalid choice: 'nope'" in err and "Traceback" not in err


def test_version_is_the_installed_distributions():
    from importlib.metadata import version
    import symsup
    assert symsup.__version__ == version("symsup")


COMMON_KEYS = {"plant_states", "method", "controlled_states", "controlled_transitions", "empty", "seconds",
               "product_states", "iterations", "phase_seconds"}


@pytest.mark.parametrize("engine", ENGINES, ids=[e.name for e in ENGINES])
def test_json_keys_same_for_engines_and_inputs(capsys, factory_files, shared_dir, engine):
    """One schema (docs/cli.md): the common keys for every engine and BDD backend, for .gen problems and CIF
    models alike."""
    plants, specs = factory_files
    cif = str(shared_dir / "models" / "cif" / "benchmarks" / "dining_philosophers" / "dining_philosophers.cif")
    for argv, counts in ((["--plant", *plants, "--spec", *specs], (9, 12, 24)), ([cif], (243, 241, 935))):
        code, out, _ = run(capsys, "synth", *argv, *engine_flags(engine), "--json", "-q")
        assert code == 0
        result = json.loads(out)
        assert COMMON_KEYS <= set(result), COMMON_KEYS - set(result)
        assert result["method"] == engine.method and isinstance(result["iterations"]["supc"], int)
        assert result.get("backend") == engine.options.get("backend")  # symbolic only, the one asked for
        assert (result["plant_states"], result["controlled_states"], result["controlled_transitions"]) == counts


def test_bad_engine_option_is_bad_input(capsys, factory_files):
    plants, specs = factory_files
    with pytest.raises(SystemExit) as info:  # the parser refuses it (tests/test_cli_outputs.py: every budget)
        run(capsys, "synth", "--plant", *plants, "--spec", *specs, "--max-nodes", "0")
    err = capsys.readouterr().err
    assert info.value.code == 2 and "--max-nodes" in err and "Traceback" not in err
