"""``symsup synth ... --reduce [-o RED.gen]``: the JSON keys, R written as .gen (read back: control-equivalent),
CIF models, and bad input (exit 2, one line, no traceback)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from symsup import synthesize
from symsup.cli import main
from symsup.examples.textbook import small_factory
from symsup.io.gen import read_gen, write_gen
from symsup.reduction import control_equivalent, reduce

sys.path.insert(0, str(Path(__file__).parents[1] / "engines"))  # the suite's engine list (tests/engines/engines.py)
from engines import ENGINES, Engine  # noqa: E402


def engine_flags(engine: Engine) -> list[str]:
    """An engine as command-line flags: --method and its options (--backend ...)."""
    return ["--method", engine.method, *(x for k, v in engine.options.items()
                                         for x in (f"--{k.replace('_', '-')}", str(v)))]


@pytest.fixture
def factory_files(tmp_path):
    problem = small_factory()
    paths = []
    for a in problem.components:
        path = tmp_path / f"{a.name}.gen"
        write_gen(a, path)
        paths.append(str(path))
    return problem, paths[:2], paths[2:]


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("engine", ENGINES, ids=[e.name for e in ENGINES])
def test_reduce_json_and_output(engine, factory_files, tmp_path, capsys):
    problem, plants, specs = factory_files
    out_path = tmp_path / "RED.gen"
    code, out, _ = _run(capsys, "synth", "--plant", *plants, "--spec", *specs, *engine_flags(engine), "--reduce",
                        "--json", "-q", "-o", str(out_path))
    assert code == 0
    result = json.loads(out)
    assert result["method"] == engine.method and result.get("backend") == engine.options.get("backend")
    if engine.method == "symbolic":  # the reduced guards of the symbolic route: never larger (docs/reduction.md)
        nodes, variables = result["guard_nodes"], result["guard_variables"]
        assert 0 < nodes["reduced"] <= nodes["restricted"] <= nodes["full"]
        assert variables["reduced"] <= variables["full"]
    sup = synthesize(problem, method="explicit")
    assert result["controlled_states"] == sup.controlled_states
    assert result["reduced_states"] == reduce(sup).num_states < sup.controlled_states
    assert result["reduced_transitions"] == reduce(sup).num_transitions
    assert result["reduce_seconds"] >= 0
    red = read_gen(str(out_path))
    assert red.num_states == result["reduced_states"] and red.name == "RED"
    assert control_equivalent(sup, red)


def test_without_reduce_no_keys(factory_files, capsys):
    _, plants, specs = factory_files
    code, out, _ = _run(capsys, "synth", "--plant", *plants, "--spec", *specs, "--json", "-q")
    assert code == 0 and "reduced_states" not in json.loads(out)


def test_reduce_rejects_non_gen_output(factory_files, tmp_path, capsys):
    _, plants, specs = factory_files
    target = tmp_path / "RED.cif"
    code, out, err = _run(capsys, "synth", "--plant", *plants, "--spec", *specs, "--reduce", "-q", "-o", str(target))
    assert code == 2 and out == ""
    assert "--reduce" in err and ".gen" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not target.exists()


def test_reduce_cif_model(shared_dir, tmp_path, capsys):
    model = shared_dir / "models/cif/benchmarks/dining_philosophers/dining_philosophers.cif"
    out_path = tmp_path / "dp_red.gen"
    code, out, _ = _run(capsys, "synth", str(model), "--reduce", "--json", "-q", "-o", str(out_path))
    assert code == 0
    result = json.loads(out)
    sup = synthesize(str(model), method="explicit")
    assert 0 < result["reduced_states"] < result["controlled_states"] == sup.controlled_states
    red = read_gen(str(out_path), controllability={n: c for n, c in sup.model.events})
    # the .gen file lists R's events in the model's order, so R reads back over the model's Σ
    assert [e.name for e in red.events] == [n for n, _ in sup.model.events]
    assert control_equivalent(sup, red)


def test_reduce_empty_supervisor(tmp_path, capsys):
    from symsup import Automaton
    plant = Automaton.build("P", {"u": False}, [("0", "u", "1")], "0", ["0", "1"])
    spec = Automaton.build("E", {"u": False}, [], "0", ["0"])  # forbids the uncontrollable u at the start
    paths = [str(tmp_path / "P.gen"), str(tmp_path / "E.gen")]
    write_gen(plant, paths[0])
    write_gen(spec, paths[1])
    out_path = tmp_path / "R.gen"
    code, out, _ = _run(capsys, "synth", "--plant", paths[0], "--spec", paths[1], "--reduce", "--json", "-q",
                        "-o", str(out_path))
    result = json.loads(out)
    assert code == 0 and result["empty"] and result["reduced_states"] == 0 and result["reduced_transitions"] == 0
    red = read_gen(str(out_path))
    assert not red.transitions and not red.marked
