"""The written supervisor's guards, checked against the controlled system they must produce (the oracle:
``cif_oracles.check_written_guards``), and the oracle itself on a hand-counted model."""
from __future__ import annotations

import sys
from pathlib import Path

import random

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.cif.writer import (_dnf, _literal, _name, check_namespace, check_sup_name, default_output, expression,
                               merge_cubes)
from symsup.errors import InputError
from symsup.explicit.statespace import StateSpace
from symsup.model.efa import BoolT, Const, EnumT, IntT, Op, Variable, VarRef

from cif_oracles import check_written_guards, observers
from test_constructs import MODELS, TWINS

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engines"))  # as tests/engines/conftest.py does
from engines import ENGINES, Engine  # noqa: E402

ENGINE_IDS = [e.name for e in ENGINES]


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_written_guards_produce_the_controlled_system(engine: Engine, tmp_path: Path, datasynth) -> None:
    """The oracle on every datasynth model. On symbolic-autoref (the slow backend) the oracle runs only where the
    written controlled system differs from symbolic-cudd's (today 1 of 108 models, req_evt_not_in_plant_ctrl:
    the two backends simplify its guards differently); an identical file is checked by the cudd case."""
    from symsup.cif import write_controlled
    cudd = next(e for e in ENGINES if e.name == "symbolic-cudd")
    tests, rows = datasynth
    checked = 0
    for name, _expected in rows:
        model = load(tests / name)
        sup = engine.synthesize(model)
        out = tmp_path / f"{engine.name}_{name}"
        if engine.name == "symbolic-autoref":
            reference = cudd.synthesize(model)
            assert sup.controlled_states == reference.controlled_states, name
            write_controlled(model, sup, out)
            write_controlled(model, reference, tmp_path / f"{cudd.name}_{name}")
            if out.read_text() == (tmp_path / f"{cudd.name}_{name}").read_text():
                checked += 1
                continue
        problem = check_written_guards(model, sup, out)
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
    monkeypatch.setattr("symsup.io.atomic.os.replace", lambda a, b: (replaced.append((a, b)), real_replace(a, b)))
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
    monkeypatch.setattr("symsup.io.atomic.os.replace", fail)
    with pytest.raises(InputError, match=f"{out}: cannot write: disk full"):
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
    for engine in ENGINES:
        sup = engine.synthesize(model)
        if engine.method == "symbolic":
            assert supervisor_automaton(model, sup) == GOLDEN_SUPERVISOR, engine.name
        assert check_written_guards(model, sup, tmp_path / f"{engine.name}.cif") is None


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


# -- the text forms: cube merging, guards in disjunctive normal form, literals, escaped names ------------------
def _covered(cubes, sizes):
    """The set of assignments (tuples over all variables) a list of cubes covers (a missing variable: any)."""
    from itertools import product
    return {x for x in product(*(range(n) for n in sizes))
            if any(all(x[v] in vals for v, vals in c.items()) for c in cubes)}


def test_merge_cubes_merges_until_no_two_differ_in_one_variable():
    # two cubes that differ only in a: one cube
    assert merge_cubes([{0: frozenset({0})}, {0: frozenset({1})}]) == [{0: frozenset({0, 1})}]
    # merging on b (the second variable) makes a merge on a possible: it needs a second round
    cubes = [{0: frozenset({0}), 1: frozenset({0})}, {0: frozenset({0}), 1: frozenset({1})},
             {0: frozenset({1}), 1: frozenset({0, 1})}]
    assert merge_cubes(cubes) == [{0: frozenset({0, 1}), 1: frozenset({0, 1})}]
    # a variable missing from a cube (any value) absorbs the other cube's values of it
    assert merge_cubes([{0: frozenset({1}), 1: frozenset({2})}, {1: frozenset({2})}]) == [{1: frozenset({2})}]
    # nothing to merge: the cubes come back as they are
    apart = [{0: frozenset({0}), 1: frozenset({0})}, {0: frozenset({1}), 1: frozenset({1})}]
    assert merge_cubes(apart) == apart


def test_merge_cubes_keeps_the_union_on_random_cubes():
    rng = random.Random(7)
    sizes = (3, 2, 4)
    for _ in range(200):
        cubes = [{v: frozenset(rng.sample(range(n), rng.randint(1, n))) for v, n in enumerate(sizes)
                  if rng.random() < 0.8} for _ in range(rng.randint(1, 6))]
        merged = merge_cubes(cubes)
        assert _covered(merged, sizes) == _covered(cubes, sizes)
        assert len(merged) <= len(cubes)


X = Variable("x", "disc", IntT(0, 3), 0, 3)
B = Variable("b", "disc", BoolT(), 0, 1)
M = Variable("m", "loc", EnumT(("idle", "busy", "off")), 0, 2, owner=0)
E = Variable("p.e", "disc", EnumT(("red", "green", "blue"), scope="p"), 0, 2)


def test_dnf_forms():
    vs = [X, B]
    assert _dnf(vs, []) == "false"
    assert _dnf(vs, [{}]) == "true"
    assert _dnf(vs, [{0: frozenset({0, 1, 2, 3})}]) == "true"  # the whole domain: no literal
    # a cube that is everything makes the disjunction true, whatever the others say
    assert _dnf(vs, [{}, {0: frozenset({1}), 1: frozenset({1})}]) == "true"
    # one term is not parenthesised; two terms with spaces are, a bare name is not
    assert _dnf(vs, [{0: frozenset({1}), 1: frozenset({1})}]) == "x = 1 and b"
    assert _dnf(vs, [{0: frozenset({1}), 1: frozenset({1})}, {0: frozenset({2}), 1: frozenset({0})}]) == (
        "(x = 1 and b) or (x = 2 and not b)")
    assert _dnf(vs, [{1: frozenset({1})}, {0: frozenset({2}), 1: frozenset({0})}]) == "b or (x = 2 and not b)"


def test_literal_forms():
    assert _literal(X, frozenset()) == "false"
    assert _literal(X, frozenset({2})) == "x = 2"
    assert _literal(X, frozenset({0, 3})) == "(x = 0 or x = 3)"
    assert (_literal(B, frozenset({1})), _literal(B, frozenset({0}))) == ("b", "not b")
    assert _literal(M, frozenset({1})) == "m.busy"
    assert _literal(M, frozenset({0, 2})) == "(m.idle or m.off)"
    assert _literal(E, frozenset({1})) == "p.e = p.green"


def test_names_escape_keywords_in_every_part():
    assert _name("g.plant.event") == "g.$plant.$event"
    assert _name("a.b") == "a.b"
    assert _literal(Variable("g.plant", "loc", EnumT(("on", "initial")), 0, 1, owner=0),
                    frozenset({1})) == "g.$plant.$initial"


# -- the construct models of issue 16 (tests/cif/models): channels are written as one edge -------------------
@pytest.mark.parametrize("name", sorted(TWINS))
def test_written_controlled_system(name: str, tmp_path: Path) -> None:
    """The controlled system loads again, gives the same count, and its guards alone produce the controlled
    states (the observer oracle); channels get one supervisor edge (no split names in the text)."""
    model = load(MODELS / f"{name}.cif")
    sup = synthesize(model)
    out = tmp_path / f"{name}.ctrlsys.cif"
    problem = check_written_guards(model, sup, out)
    assert problem is None, problem
    text = out.read_text()
    assert "!" not in text.split("supervisor automaton")[-1]
    assert synthesize(load(out)).controlled_states == sup.controlled_states


def test_expression_text_of_every_form():
    """The CIF text of IR expressions (a channel pair's enabling condition): constants of each type, variables,
    a location test, every operator, fully parenthesised."""
    x, b, m = (VarRef(0, X.type), VarRef(1, B.type), VarRef(2, M.type))
    e = VarRef(3, E.type)
    vs = [X, B, M, E]
    one, two = Const(1, X.type), Const(2, X.type)
    assert [expression(vs, c) for c in (Const(1, BoolT()), Const(0, BoolT()), one, Const(2, E.type))] == [
        "true", "false", "1", "p.blue"]
    assert expression(vs, Const(0, EnumT(("a", "b")))) == "a"  # a literal of the root scope
    assert [expression(vs, v) for v in (x, b, m, e)] == ["x", "b", "m", "p.e"]
    assert expression(vs, Op("eq", (m, Const(1, M.type)), BoolT())) == "m.busy"
    assert expression(vs, Op("eq", (x, one), BoolT())) == "(x = 1)"
    assert expression(vs, Op("eq", (one, x), BoolT())) == "(1 = x)"
    infix = {"and": "and", "or": "or", "=>": "=>", "<=>": "<=>", "eq": "=", "ne": "!=", "lt": "<", "le": "<=",
             "gt": ">", "ge": ">=", "add": "+", "sub": "-", "mul": "*", "div": "div", "mod": "mod"}
    for op, text in infix.items():
        assert expression(vs, Op(op, (x, two), X.type)) == f"(x {text} 2)"
    assert expression(vs, Op("not", (b,), BoolT())) == "(not b)"
    assert expression(vs, Op("neg", (x,), X.type)) == "(-x)"
    assert expression(vs, Op("ite", (b, one, two), X.type)) == "(if b: 1 else 2 end)"
    assert expression(vs, Op("max", (x, Op("abs", (Op("neg", (x,), X.type),), X.type)), X.type)) == "max(x, abs((-x)))"


def test_default_output_and_name_checks():
    assert default_output("dir/model.cif") == Path("dir/model.ctrlsys.cif")
    assert default_output(Path("m.txt")) == Path("m.txt.ctrlsys.cif")
    assert default_output("a.cif.cif") == Path("a.cif.ctrlsys.cif")
    for good in ("sup", "S_2", "_x"):
        check_sup_name(good)
    for bad in ("2s", "a.b", "plant", "s-1", ""):
        with pytest.raises(InputError, match=f"--sup-name: {bad!r} is not a valid CIF identifier"):
            check_sup_name(bad)
    for good in ("a", "a.b_1", "x.y.z"):
        check_namespace(good)
    for bad in ("a..b", "a.plant", ".a", "a b", "1a"):
        with pytest.raises(InputError, match="is not a dot-separated list of CIF identifiers"):
            check_namespace(bad)


@pytest.mark.parametrize("tail", ["", "\n\n", " \t\n"])
def test_only_trailing_newlines_are_trimmed(tmp_path: Path, tail: str) -> None:
    """The input ends in a comment ending in X (a character a wrong strip set would take) and ``tail``:
    everything but the trailing newlines is kept."""
    from symsup.cif import write_controlled
    from symsup.cif.writer import supervisor_automaton
    src = tmp_path / "small.cif"
    src.write_text(SMALL + tail)
    model = load(src)
    sup = synthesize(model)
    write_controlled(model, sup, tmp_path / "o.cif")
    kept = (SMALL + tail).rstrip("\n")
    assert (tmp_path / "o.cif").read_text() == kept + "\n\n" + supervisor_automaton(model, sup, "sup2") + "\n"


def test_supervisor_name_and_namespace(tmp_path: Path) -> None:
    """``sup_name`` names the automaton (a taken name gets 2, 3, ...; a bad one is refused before anything is
    written); ``namespace`` a.b wraps the whole result in groups a and b, the annotations of the specification
    staying first."""
    from symsup.cif import write_controlled
    from symsup.cif.writer import supervisor_automaton
    src = tmp_path / "small.cif"
    src.write_text(SMALL)
    model = load(src)
    sup = synthesize(model)
    assert write_controlled(model, sup, tmp_path / "n.cif", sup_name="S") == "S"
    assert (tmp_path / "n.cif").read_text() == SMALL + "\n\n" + supervisor_automaton(model, sup, "S") + "\n"
    assert "supervisor automaton S:" in (tmp_path / "n.cif").read_text()
    assert write_controlled(model, sup, tmp_path / "n2.cif", sup_name="sup") == "sup2"
    assert write_controlled(model, sup, tmp_path / "n3.cif", sup_name="p") == "p2"
    for kwargs, message in [({"sup_name": "plant"}, "--sup-name"), ({"namespace": "a..b"}, "--sup-namespace")]:
        with pytest.raises(InputError, match=message):
            write_controlled(model, sup, tmp_path / "bad.cif", **kwargs)
        assert not (tmp_path / "bad.cif").exists()
    assert write_controlled(model, sup, tmp_path / "ns.cif", namespace="a.b") == "sup2"
    body = SMALL + "\n\n" + supervisor_automaton(model, sup, "sup2") + "\n"
    assert (tmp_path / "ns.cif").read_text() == "group a:\ngroup b:\n" + body + "end\nend\n"
    annotated = tmp_path / "annotated.cif"
    annotated.write_text('@@doc("x")\n' + SMALL)
    model = load(annotated)
    write_controlled(model, synthesize(model), tmp_path / "ans.cif", namespace="x.y", sup_name="K")
    text = (tmp_path / "ans.cif").read_text()
    assert text.startswith('@@doc("x")\ngroup x:\ngroup y:\n\n// a model') and text.endswith("end\nend\nend\n")
    assert synthesize(load(tmp_path / "ans.cif")).controlled_states == 1


CHANNEL = """// a controllable channel c: two senders (never able to send in the same state), one receiver
controllable void c; uncontrollable u;
plant automaton turn:
  location A: initial; marked; edge u goto B;
  location B: marked; edge u goto A;
end
plant automaton s1: location: initial; marked; edge c! when turn.A; end
plant automaton s2: location: initial; marked; edge c! when turn.B; end
plant automaton r:
  disc int[0..3] n = 0;
  location: initial; marked; edge c? when n < 3 do n := n + 1;
end
requirement invariant not (r.n = 2 and turn.B);
requirement invariant r.n < 3;
"""


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_a_split_channel_gets_one_edge_guarded_per_pair(tmp_path: Path, engine: Engine) -> None:
    """The split channel (c!s1?r, c!s2?r) is written as one edge for c: the disjunction over the pairs of "this
    pair can communicate and its guard holds" (here both pairs are restricted on r.n, one in each location of
    turn); the observer oracle checks that the written guards alone produce the controlled states."""
    src = tmp_path / "channel.cif"
    src.write_text(CHANNEL)
    model = load(src)
    sup = engine.synthesize(model)
    out = tmp_path / "channel.ctrlsys.cif"
    assert check_written_guards(model, sup, out) is None
    edges = [ln for ln in out.read_text().split("supervisor automaton")[1].splitlines() if "edge" in ln]
    assert len(edges) == 1 and edges[0].startswith("    edge c when ((") and " or " in edges[0]
    assert "turn.A" in edges[0] and "turn.B" in edges[0] and "r.n" in edges[0]
    assert engine.synthesize(load(out)).controlled_states == sup.controlled_states


@pytest.mark.parametrize("variant, edge", [
    ("free", "    edge c when ((((true and turn.A) and (true and (r.n < 3))))) or "
             "((((true and turn.B) and (true and (r.n < 3)))));"),
    ("one", "    edge c when (((true and turn.A) and (true and (r.n < 3))));"),
    ("never", "    edge c when false;"),
])
def test_split_channel_edge_text(tmp_path: Path, variant: str, edge: str) -> None:
    """The exact edge of a split channel: with no requirement every pair's guard is true and the edge is the
    disjunction of the pairs' conditions; with s2 never allowed to send (its send sets a forbidden flag) only the
    pair of s1 is kept, without a disjunction; with c never allowed (r.n = 0 an invariant) no pair is kept: false."""
    from symsup.cif.writer import supervisor_automaton
    free = CHANNEL.replace("requirement invariant not (r.n = 2 and turn.B);\nrequirement invariant r.n < 3;\n", "")
    text = {"free": free,
            "one": free.replace("plant automaton s2: location: initial; marked; edge c! when turn.B; end",
                                "plant automaton s2: disc bool sent = false;\n"
                                "  location: initial; marked; edge c! when turn.B do sent := true;\nend")
            + "requirement invariant not s2.sent;\n",
            "never": CHANNEL + "requirement invariant r.n = 0;\n"}[variant]
    src = tmp_path / "channel.cif"
    src.write_text(text)
    model = load(src)
    sup = synthesize(model)
    assert [ln for ln in supervisor_automaton(model, sup).splitlines() if "edge" in ln] == [edge]
    assert check_written_guards(model, sup, tmp_path / "out.cif") is None
