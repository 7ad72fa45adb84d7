"""The written supervisor's guards, checked against the controlled system they must produce (the oracle:
``cif_oracles.check_written_guards``), and the oracle itself on a hand-counted model."""
from __future__ import annotations

from pathlib import Path

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.explicit.statespace import StateSpace

from cif_oracles import check_written_guards, observers


@pytest.mark.parametrize("method", ["symbolic", "explicit"])
def test_written_guards_produce_the_controlled_system(method: str, tmp_path: Path, datasynth) -> None:
    tests, rows = datasynth
    checked = 0
    for name, expected in rows:
        model = load(tests / name)
        problem = check_written_guards(model, synthesize(model, method=method), tmp_path / f"{method}_{name}")
        assert problem is None, f"{name}: {problem}"
        checked += 1
    assert checked == len(rows)


OBSERVED = """
controllable c_on, c_off;
uncontrollable u_tick;
plant automaton machine:
  location idle: initial; marked; edge c_on goto busy;
  location busy: edge c_off goto idle; edge u_tick;
end
requirement automaton limit:
  disc int[0..2] ticks = 0;
  location free: initial; marked;
    edge u_tick when ticks < 2 do ticks := ticks + 1;
    edge c_off do ticks := 0 goto free;
end
requirement invariant machine.idle or limit.ticks < 2;
"""


def test_observers_track_without_blocking(tmp_path: Path) -> None:
    """The oracle itself: the requirement stops blocking (u_tick at ticks = 2 now occurs and leaves ticks at 2),
    its invariant is gone, and it still tracks ticks; the states are counted by hand: idle with ticks 0 (c_off
    resets), busy with ticks 0, 1, 2 — four; under the requirement a third u_tick is bad, and u_tick is
    uncontrollable, so supC keeps idle alone."""
    path = tmp_path / "observed.cif"
    path.write_text(OBSERVED)
    model = load(path)
    original = StateSpace(model.efa)
    observed = StateSpace(observers(model.efa))
    names = [v.name for v in model.efa.variables]
    ticks = names.index("limit.ticks")
    assert sorted(r[ticks] for r in observed.states.tolist()) == [0, 0, 1, 2]
    assert observed.num_states == 4 and not observed.bad.any()
    assert original.bad.any()  # the requirement made some states bad before
    assert synthesize(model, method="explicit").controlled_states == 1


SMALL = """// a model whose text the writer must keep: trailing blanks after the last newline-free line
controllable c;
plant automaton p:
  location a: initial; marked; edge c goto b;
  location b: edge c goto a;
end
requirement automaton sup:  // the name the supervisor would take
  location: initial; marked; edge c;
end
requirement invariant not p.b;   // X"""


def test_written_file_is_the_input_plus_the_supervisor(tmp_path: Path, monkeypatch) -> None:
    """The output is the input text (trailing newlines trimmed, nothing else) and one supervisor automaton
    named apart from the model's declarations; it is written atomically: a temporary file beside the target,
    then os.replace."""
    from symsup.cif import write_controlled
    from symsup.cif.writer import supervisor_automaton
    src = tmp_path / "small.cif"
    src.write_text(SMALL + " \t\n\n", encoding="utf-8")  # trailing blanks of the last line stay
    model = load(src)
    sup = synthesize(model)
    replaced = []
    real_replace = __import__("os").replace
    monkeypatch.setattr("symsup.cif.writer.os.replace", lambda a, b: (replaced.append((a, b)), real_replace(a, b)))
    out = tmp_path / "out" / "small.ctrlsys.cif"
    out.parent.mkdir()
    write_controlled(model, sup, out)
    text = out.read_text(encoding="utf-8")
    automaton = supervisor_automaton(model, sup)
    assert text == SMALL + " \t\n\n" + automaton + "\n"
    assert automaton.startswith("supervisor automaton sup2:") and "edge c when false;" in automaton
    (tmp, target), = replaced
    assert Path(target) == out and Path(tmp).parent == out.parent
    assert Path(tmp).name.startswith(".small.ctrlsys.cif.") and tmp.endswith(".tmp")
    assert synthesize(load(out)).controlled_states == sup.controlled_states == 1


def test_a_failed_write_leaves_nothing_behind(tmp_path: Path, monkeypatch) -> None:
    from symsup.cif import write_controlled
    src = tmp_path / "small.cif"
    src.write_text(SMALL, encoding="utf-8")
    model = load(src)
    sup = synthesize(model)
    out = tmp_path / "small.ctrlsys.cif"
    out.write_text("previous result")

    def fail(a, b):
        raise OSError("disk full")
    monkeypatch.setattr("symsup.cif.writer.os.replace", fail)
    with pytest.raises(OSError, match="disk full"):
        write_controlled(model, sup, out)
    assert out.read_text() == "previous result" and sorted(p.name for p in tmp_path.iterdir()) == [
        "small.cif", "small.ctrlsys.cif"]


GOLDEN_MODEL = """controllable start, stop, $event;
uncontrollable done;
enum Mode = AUTO, MANUAL, SERVICE;
plant automaton m:
  disc Mode mode in any;
  disc int[0..3] n = 0;
  disc bool busy = false;
  location idle: initial; marked;
    edge start when n < 3 do n := n + 1, busy := true goto run;
    edge $event do mode := MANUAL goto off;
  location run: edge done do busy := false goto idle; edge stop goto idle;
  location off: edge start goto idle;
end
requirement invariant not (m.n = 3 and m.mode = SERVICE);
requirement invariant m.off => m.n < 2;
requirement start needs m.mode != AUTO or m.n = 0;
"""
# Checked by hand: under AUTO only n = 0 → 1 is possible, so AUTO with n = 2 is outside the controlled states
# and the guard may admit it; SERVICE may not reach n = 3 (n = 2 → 3 disabled); $event leads to off, where n < 2.
GOLDEN_SUPERVISOR = """supervisor automaton sup:
  location:
    initial;
    marked;
    edge start when ((m.idle or m.run) and m.mode = AUTO and (m.n = 0 or m.n = 2)) or ((m.idle or m.run) and \
m.mode = MANUAL) or ((m.idle or m.run) and m.mode = SERVICE and (m.n = 0 or m.n = 1)) or m.off;
    edge stop when true;
    edge $event when (m.n = 0 or m.n = 1);
end"""


def test_the_supervisor_text_is_stable(tmp_path: Path) -> None:
    """The exact text of the symbolic engine's supervisor (its guards are simplified against the controlled
    states; the explicit engine's cubes are larger, and both must mean the same): keyword names escaped
    ($event), location and value alternatives parenthesised, cubes merged over a variable's values, a guard that
    is always true written as true."""
    from symsup.cif.writer import supervisor_automaton
    path = tmp_path / "golden.cif"
    path.write_text(GOLDEN_MODEL)
    model = load(path)
    for method in ("symbolic", "explicit"):
        sup = synthesize(model, method=method)
        if method == "symbolic":
            assert supervisor_automaton(model, sup) == GOLDEN_SUPERVISOR
        assert check_written_guards(model, sup, tmp_path / f"{method}.cif") is None


@pytest.mark.parametrize("folder", ["src", 's"r\\c'])
def test_imports_are_re_pointed_from_the_output(tmp_path: Path, folder: str) -> None:
    """Imports (at the top and inside a group) are rewritten relative to where the output is written (quotes
    and backslashes of the path escaped); the rest of the text is untouched, and the written file loads and
    gives the same supervisor."""
    from symsup.cif import write_controlled
    (tmp_path / folder / "lib").mkdir(parents=True)
    (tmp_path / folder / "lib" / "plant.cif").write_text(
        "controllable c;\nplant automaton p:\n  location a: initial; marked; edge c goto b;\n"
        "  location b: edge c goto a;\nend\n")
    (tmp_path / folder / "lib" / "req.cif").write_text(
        "requirement automaton r:\n  location x: initial; marked; edge c goto y;\n  location y: edge c goto x;\nend\n")
    main = tmp_path / folder / "main.cif"
    main.write_text('import "lib/plant.cif";\ngroup g:\n  import "lib/req.cif";\nend\n')
    model = load(main)
    sup = synthesize(model)
    out = tmp_path / "out" / "deeper" / "main.ctrlsys.cif"
    out.parent.mkdir(parents=True)
    write_controlled(model, sup, out)
    head = out.read_text().split("\n\n")[0]
    quoted = folder.replace("\\", "\\\\").replace('"', '\\"')
    assert head == f'import "../../{quoted}/lib/plant.cif";\ngroup g:\n  import "../../{quoted}/lib/req.cif";\nend'
    again = load(out)
    assert [a.name for a in again.efa.automata] == ["p", "g.r", "sup"]
    assert synthesize(again).controlled_states == sup.controlled_states == 2
