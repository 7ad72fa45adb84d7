"""Explanations on CIF models: a hand-made model with known answers, consistency of the per-state analysis
with the enumerated graph, every engine's supervisor (explicit, symbolic with each BDD backend), the
dining-philosophers benchmark, the CLI."""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

from symsup.cli import main
from symsup.cif.minimal import load_model
from symsup.explain.cif import CifExplainer, CifSystem, why_blocking_cif

sys.path.insert(0, str(Path(__file__).parents[1] / "engines"))  # the suite's engine list (tests/engines/engines.py)
from engines import ENGINES  # noqa: E402

MODEL = """
controllable start, stop;
uncontrollable done, fail;
plant automaton M:
  location idle: initial; marked; edge start goto busy;
  location busy: edge done goto idle; edge fail goto broken;
  location broken: edge stop goto idle;
end
plant automaton C:
  disc int[0..3] n = 0;
  location: initial; marked; edge done do n := n + 1;
end
requirement automaton R:
  location first: initial; marked; edge fail goto second;
  location second: marked;
end
requirement invariant C.n <= 2;
plant automaton minimal_twice:
  location s0: initial; edge start goto s1;
  location s1: edge done goto s2;
  location s2: edge start goto s3;
  location s3: edge done goto s4;
  location s4: marked;
end
plant automaton minimal_thrice:
  location s0: initial; edge start goto s1;
  location s1: edge done goto s2;
  location s2: edge start goto s3;
  location s3: edge done goto s4;
  location s4: edge start goto s5;
  location s5: marked;
end
"""
BENCH = Path(__file__).resolve().parents[3] / "shared/models/cif/benchmarks/dining_philosophers/dining_philosophers.cif"
MINIMAL_DP = """
plant automaton minimal_one_eats:
  location s0: initial; edge p1.take_left goto s1;
  location s1: edge p1.take_right goto s2;
  location s2: edge p1.release_both goto s3;
  location s3: marked;
end
plant automaton minimal_all_left:
  location s0: initial; edge p1.take_left goto s1;
  location s1: edge p2.take_left goto s2;
  location s2: edge p3.take_left goto s3;
  location s3: edge p4.take_left goto s4;
  location s4: edge p5.take_left goto s5;
  location s5: marked;
end
"""


@pytest.fixture(scope="module")
def hand(tmp_path_factory):
    path = tmp_path_factory.mktemp("cif") / "hand.cif"
    path.write_text(MODEL)
    return path


@pytest.fixture(scope="module")
def dp(tmp_path_factory):
    assert BENCH.exists(), f"{BENCH} is missing: the CIF benchmarks in ../shared are required"
    path = tmp_path_factory.mktemp("cif") / "dp.cif"
    shutil.copy(BENCH, path)
    path.write_text(path.read_text() + MINIMAL_DP)
    return path


def _explainers(path, names=None):
    """(system, minimal automata, {engine name: explainer}) for every engine of the suite, the explicit first."""
    model, automata = load_model(path, names)
    system = CifSystem(model)
    return system, automata, {e.name: CifExplainer(model, e.synthesize(model), system) for e in ENGINES}


def _check_run(system, trace):
    """Every step of the trace is an edge of the enumerated graph; returns the last state."""
    names = [v.name for v in system.efa.variables]
    rows = [system.parse_state(",".join(f"{n}={dict(s)[n]}" for n in names)) for s in trace.states]
    for k, ev in enumerate(trace.events):
        assert (system.event(ev), rows[k + 1]) in system.successors(rows[k])
    return rows[-1]


def test_minimal_automata_taken_out(hand):
    model, automata = load_model(hand)
    assert sorted(a.name for a in automata) == ["minimal_thrice", "minimal_twice"]
    assert not any(a.name.startswith("minimal_") for a in model.efa.automata)
    _, only = load_model(hand, ["minimal_twice"])
    assert [a.name for a in only] == ["minimal_twice"]


def test_analysis_matches_graph(hand):
    system, _, _ = _explainers(hand)
    for i, q in enumerate(system.rows):
        assert bool(system.graph.bad[i]) == bool(system.violations(q)), system.label(q)
        for e in range(len(system.events)):
            plants, specs = system.plant_blockers(q, e), system.spec_blockers(q, e)
            assert (not plants and not specs) == bool(system.steps(q, e)), (system.label(q), e)


def test_handmade_answers(hand):
    system, _, ex = _explainers(hand)
    answers = {}
    for m, x in ex.items():
        a = x.why_disabled("M=idle,C.n=2,R=first", "start")
        assert a.kind == "violation" and a.trace.events == ("start", "done")
        assert a.violation == {"event": None, "specifications": ["(C.n <= 2)"]}
        b = x.why_disabled("M=idle,C.n=0,R=second", "start")
        assert b.kind == "violation" and b.trace.events == ("start",)
        assert b.violation == {"event": "fail", "specifications": ["R"]}
        assert x.why_disabled("M=idle,C.n=1,R=first", "start").kind == "enabled"
        assert x.why_disabled("M=busy,C.n=0,R=first", "done").kind == "uncontrollable"
        assert x.why_disabled("M=idle,C.n=0,R=first", "stop").kind == "plant"
        r = x.why_removed("M=busy,C.n=3,R=first")
        assert r.violation["event"] == "done" and "range" in r.violation["specifications"][0]
        answers[m] = [a.to_dict(), b.to_dict(), r.to_dict()]
    assert all(a == answers["explicit"] for a in answers.values()), answers


def test_handmade_minimal(hand):
    system, automata, ex = _explainers(hand)
    by = {a.name: a for a in automata}
    for x in ex.values():
        assert x.check_minimal([by["minimal_twice"]]).admitted
        res = x.check_minimal([by["minimal_thrice"]])
        assert not res.admitted and res.reason_kind == "disabled"
        assert res.counterexample == ("start", "done", "start", "done", "start")
        assert res.explanation.violation["event"] is None
        _check_run(system, res.trace)
    w = why_blocking_cif(system)  # done would overflow C.n at 3 and R forbids a second fail
    assert w.kind == "deadlock" and len(w.trace.events) == 10
    end = _check_run(system, w.trace)
    assert system.label(end) == "M=busy,R=second,C.n=3" and not system.successors(end)


def test_engines_agree_and_paths_are_real(dp):
    system, automata, ex = _explainers(dp)
    contains = {m: x.regions.in_supervisor for m, x in ex.items()}
    assert all(len({c(q) for c in contains.values()}) == 1 for q in system.rows)
    n = 0
    for q in system.rows:
        if not contains["explicit"](q):
            continue
        for e, d in system.successors(q):
            if system.events[e].controllable and not contains["explicit"](d):
                label = system.label(q)
                a, *others = (x.why_disabled(label, system.events[e].name) for x in ex.values())
                assert all(b.to_dict() == a.to_dict() for b in others) and a.kind == "blocking"
                end = _check_run(system, a.trace)
                assert not ex["explicit"].regions.coreachable(end) or not ex["explicit"].regions.in_fixpoint(end)
                n += 1
    assert n == 10  # take_left / take_right of the fifth philosopher to pick a fork, all left or all right


def test_dining_philosophers_answers(dp):
    system, automata, ex = _explainers(dp)
    by = {a.name: a for a in automata}
    for x in ex.values():
        assert x.check_minimal([by["minimal_one_eats"]]).admitted
        res = x.check_minimal([by["minimal_all_left"]])
        assert res.counterexample == tuple(f"p{i}.take_left" for i in range(1, 6))
        assert res.explanation.kind == "blocking" and res.explanation.unreachable_marking
    w = why_blocking_cif(system)
    assert w.kind == "deadlock" and len(w.trace.events) == 5
    end = _check_run(system, w.trace)
    assert not system.successors(end) and not system.marked(end)


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli(hand, capsys, tmp_path):
    rc, out, _ = _run(capsys, ["synth", str(hand), "--minimal", "-q", "--json", "--method", "explicit"])
    res = json.loads(out)  # A = minimal_twice ‖ minimal_thrice (same alphabet): the strings of minimal_twice
    assert rc == 0 and res["minimal_admitted"] is True and res["controlled_states"] > 0
    rc, out, _ = _run(capsys, ["synth", str(hand), "--minimal", "minimal_thrice", "-q", "--json"])
    res = json.loads(out)
    assert rc == 0 and res["minimal_admitted"] is False and res["counterexample"][-1] == "start"
    dot = tmp_path / "w.dot"
    rc, out, _ = _run(capsys, ["explain", str(hand), "--state", "M=idle,C.n=2,R=first", "--event", "start",
                               "--dot", str(dot)])
    assert rc == 0 and out.startswith("violation:") and "requirement invariant (C.n <= 2)" in out
    assert "start #1" in dot.read_text() and "style=dashed" in dot.read_text()
    rc, out, _ = _run(capsys, ["explain", str(hand), "--blocking", "--json"])
    assert json.loads(out)["kind"] == "deadlock"
    for bad in (["--state", "M=idle", "--event", "start"], ["--state", "M=nowhere", "--event", "start"],
                ["--state", "X=1", "--event", "start"], ["--state", "C.n=9", "--event", "start"],
                ["--state", "M=idle,C.n=0,R=first", "--event", "zz"], ["--minimal", "nope"]):
        rc, out, err = _run(capsys, ["explain", str(hand)] + bad)
        assert rc == 2 and err.strip() and "Traceback" not in err, bad
