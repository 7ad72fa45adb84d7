"""``symsup synth --minimal`` and ``symsup explain`` on .gen files of the hand-made problem."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from explain_helpers import CTRL, handmade, sequence

from symsup.cli import main
from symsup.io.gen import write_gen

sys.path.insert(0, str(Path(__file__).parents[1] / "engines"))  # the suite's engine list (tests/engines/engines.py)
from engines import ENGINES, Engine  # noqa: E402


def engine_flags(engine: Engine) -> list[str]:
    """An engine as command-line flags: --method and its options (--backend ...)."""
    return ["--method", engine.method, *(x for k, v in engine.options.items()
                                         for x in (f"--{k.replace('_', '-')}", str(v)))]


@pytest.fixture()
def files(tmp_path):
    p = handmade()
    paths = {}
    for a in p.components + (sequence("A_ok", ["h"], CTRL), sequence("A_bad", ["h", "d"], CTRL)):
        paths[a.name] = str(tmp_path / f"{a.name}.gen")
        write_gen(a, paths[a.name])
    return paths


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.mark.parametrize("engine", ENGINES, ids=[e.name for e in ENGINES])
def test_synth_minimal_json(files, capsys, engine):
    base = ["synth", "--plant", files["G"], "--spec", files["E"], *engine_flags(engine), "--json", "-q"]
    rc, out, _ = _run(capsys, base + ["--minimal", files["A_ok"]])
    res = json.loads(out)
    assert rc == 0 and res["minimal_admitted"] is True and res["counterexample"] is None
    rc, out, _ = _run(capsys, base + ["--minimal", files["A_bad"]])
    res = json.loads(out)
    assert res["minimal_admitted"] is False and res["counterexample"] == ["h", "d"] and "E forbids" in res["reason"]


def test_explain_text_json_dot(files, capsys, tmp_path):
    base = ["explain", "--plant", files["G"], "--spec", files["E"]]
    rc, out, _ = _run(capsys, base + ["--state", "0.x", "--event", "d"])
    assert rc == 0 and "violation" in out and "[3] G=6  E=x" in out and "--v--> (uncontrollable" in out
    dot = tmp_path / "run.dot"
    rc, out, _ = _run(capsys, base + ["--state", "G=0,E=x", "--event", "d", "--json", "--dot", str(dot)])
    res = json.loads(out)
    assert res["kind"] == "violation" and res["trace"]["events"] == ["d", "v", "w"]
    assert "cluster_0" in dot.read_text() and '"d #1"' in dot.read_text()
    rc, out, _ = _run(capsys, base + ["--blocking", "--json"])
    assert json.loads(out)["kind"] == "deadlock"
    rc, out, _ = _run(capsys, base + ["--minimal", files["A_bad"]])
    assert "NOT admitted" in out and "h d" in out


def test_bad_input_exits_2(files, capsys):
    base = ["explain", "--plant", files["G"], "--spec", files["E"]]
    for extra in (["--state", "0.nope", "--event", "d"], ["--state", "0.x", "--event", "zz"], []):
        rc, out, err = _run(capsys, base + extra)
        assert rc == 2 and "Traceback" not in err and err.strip()
