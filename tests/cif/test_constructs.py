"""The CIF constructs ESCET's data-based synthesis supports beyond plain automata (issue 16): algebraic
variables defined by equations, channels in plants, internal functions evaluated statically, namespaces,
group definitions at depth. Each model in ``models/`` has a twin without the construct (``NAME.twin.cif``,
written by hand); both engines must give the twin's counts, which are stated here (and reasoned in the
models' comments where small). What the supported-specifications page rules out is rejected as
``file:line:col: unsupported: ...``."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

from symsup import synthesize
from symsup.cif import load, write_controlled
from symsup.errors import InputError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engines"))  # as tests/engines/conftest.py does
from engines import ENGINES, Engine  # noqa: E402

MODELS = Path(__file__).with_name("models")

# model: (plant states, controlled states)
TWINS = {
    "alg_locations": (11, 10),
    "alg_equation": (8, 4),
    "channel_data": (4, 4),
    "channel_multi": (12, 38),
    "channel_needs": (36, 32),
    "channel_void": (6, 4),
    "channel_params": (5, 3),
    "function": (4, 4),
    "namespace_defs": (4, 3),
}


def counts(path: Path, engine: Engine) -> tuple[int, int]:
    from symsup.synthesis import plant_states
    model = load(path)
    return plant_states(model, method=engine.method, **engine.options), engine.synthesize(model).controlled_states


def test_every_model_has_a_twin_and_a_row():
    names = {p.name[:-4] for p in MODELS.glob("*.cif") if not p.name.endswith(".twin.cif")}
    assert names == set(TWINS)
    assert all((MODELS / f"{n}.twin.cif").exists() for n in names)


@pytest.mark.parametrize("engine", ENGINES, ids=[e.name for e in ENGINES])
@pytest.mark.parametrize("name", sorted(TWINS))
def test_construct_matches_its_twin(name: str, engine: Engine) -> None:
    got = counts(MODELS / f"{name}.cif", engine)
    twin = counts(MODELS / f"{name}.twin.cif", engine)
    assert got == twin == TWINS[name], (got, twin)


def test_channel_variants_are_named_by_sender_and_receiver() -> None:
    events = [n for n, _ in load(MODELS / "channel_multi.cif").efa.events]
    assert sorted(n for n in events if n.startswith("put")) == [
        "put!p1?b1", "put!p1?b2", "put!p2?b1", "put!p2?b2"]
    assert [n for n, _ in load(MODELS / "channel_data.cif").efa.events] == ["ch"]  # one pair: the name stays


def test_event_requirements_reach_every_pair_of_a_split_channel(tmp_path: Path) -> None:
    """``needs`` and ``disables`` on a channel constrain each (sender, receiver) pair event, and the written
    controlled system keeps them: reloaded, it has the same supervisor."""
    model = load(MODELS / "channel_needs.cif")
    pairs = [i for i, (n, _) in enumerate(model.efa.events) if n.startswith("put")]
    assert len(pairs) == 4 and all(len(model.efa.requirement_needs[i]) == 2 for i in pairs)
    out = tmp_path / "needs.ctrlsys.cif"
    write_controlled(model, synthesize(model), out)
    assert synthesize(load(out)).controlled_states == TWINS["channel_needs"][1]


def test_channel_value_is_the_senders() -> None:
    """The received value is the sent expression evaluated before the step: a sender that sends n and then
    increments it delivers the old n."""
    model = load(MODELS / "channel_data.cif")
    assert [v.name for v in model.efa.variables] == ["s.n", "r.v"]
    sup = synthesize(model, method="explicit")
    assert {tuple(int(x) for x in s) for s in sup.state_tuples()} == {(0, 0), (1, 0), (2, 1), (0, 2)}


REJECTED = [
    # (text, message start, line, column)
    ("controllable event int[0..1] c;\nplant automaton p: location: initial; marked; edge c!0; end\n"
     "requirement automaton r: location: initial; marked; edge c?; end\n",
     "unsupported: channel communication (send/receive) in a requirement automaton", 3, 58),
    ("controllable event void go;\nplant automaton a: location: initial; marked; edge go!; end\n"
     "plant automaton b: location: initial; marked; edge go!; end\n"
     "plant automaton r: location: initial; marked; edge go?; end\n",
     "unsupported: nondeterministic controllable channel 'go'", 2, 52),
    ("controllable event int[0..1] c;\nplant automaton p: location: initial; marked; edge c!; end\n",
     "sending on channel 'c' needs a value", 2, 52),
    ("controllable c;\nplant automaton p: location: initial; marked; edge c!; end\n",
     "cannot send on 'c': not a channel", 2, 52),
    ("controllable event void c;\nplant automaton p: disc bool b; location: initial; marked; edge c? do b := ?; "
     "end\nplant automaton q: location: initial; marked; edge c!; end\n",
     "channel 'c' is void", 2, 65),
    ("controllable a;\nfunc int f(int x): return x + 1; end\nplant automaton p: disc int[0..3] x;\n"
     "location: initial; marked; edge a when x < 3 do x := f(x); end\n",
     "unsupported: call of function 'f' that cannot be computed statically", 4, 55),
    ('controllable a;\nfunc int f(int x): "java:a.b.C.f";\nplant automaton p: location: initial; marked; '
     "edge a; end\n", "unsupported: external function", 2, 20),
    ("controllable a;\nfunc int f(): int i; while true: i := i; end end\nconst int k = f();\n"
     "plant automaton p: location: initial; marked; edge a; end\n", "function 'f' did not return", 2, 34),
    ("controllable a;\nplant automaton p: alg int x;\nlocation l1: initial; marked; equation x = 1; edge a goto l2;\n"
     "location l2: edge a goto l1; end\n", "algebraic variable 'x' has no equation in location 'l2'", 4, 1),
    ("controllable a;\nplant automaton p: cont t; location: initial; marked; equation t' = 1; edge a; end\n",
     "unsupported: continuous variable", 2, 20),
    ("controllable a;\nplant automaton p: alg bool x; location: initial; marked; equation x' = true; edge a; end\n",
     "unsupported: derivative equation", 2, 68),
    ("controllable a;\nplant automaton p: alg bool x = true; location: initial; marked; equation x = true; "
     "edge a; end\n", "equation for 'x': not an algebraic variable declared without a value", 2, 75),
    ("controllable a;\nnamespace x;\nplant automaton p: location: initial; marked; edge a; end\n",
     "a namespace declaration must come first", 2, 1),
]


@pytest.mark.parametrize("text, message, line, column", REJECTED)
def test_rejected_with_position(text: str, message: str, line: int, column: int, tmp_path: Path) -> None:
    path = tmp_path / "m.cif"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load(path)
    err = info.value
    assert err.message.startswith(message), err.message
    assert (err.file, err.line, err.column) == (str(path), line, column), str(err)


def test_import_of_a_library_with_a_channel_and_an_algebraic_variable(tmp_path: Path) -> None:
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "defs.cif").write_text(
        "controllable event int[0..2] ch;\nplant automaton def Src(): disc int[0..2] n = 0; alg bool top;\n"
        "equation top = n = 2;\nlocation: initial; marked; edge ch!n when not top do n := n + 1; end\n")
    main = tmp_path / "main.cif"
    main.write_text('import "lib/defs.cif";\ns: Src();\n'
                    "plant automaton r: disc int[0..2] v; location: initial; marked; edge ch? do v := ?; end\n")
    for engine in ENGINES:
        sup = engine.synthesize(load(main))
        assert sup.controlled_states == 3, engine.name  # (n, v) = (0,0), (1,0), (2,1)
    out = tmp_path / "out" / "main.ctrlsys.cif"
    out.parent.mkdir()
    model = load(main)
    write_controlled(model, synthesize(model), out)
    assert synthesize(load(out)).controlled_states == 3


def test_benchmarks_load(benchmarks) -> None:
    """Every model of ../shared/models/cif/benchmarks loads. A file that another one imports is a part: it may
    fail alone only as a fragment (no plants, or names its importer declares)."""
    import re
    files = sorted(benchmarks.rglob("*.cif"))
    imported = {(f.parent / m).resolve() for f in files
                for m in re.findall(r'^\s*import\s+"([^"]+)"', f.read_text(), re.M)}
    assert len(files) > 20
    failures, loaded = [], 0
    for f in files:
        try:
            load(f)
            loaded += 1
        except InputError as exc:
            fragment = exc.message.startswith(("unsupported: specification without plant automata", "unknown name"))
            if f.resolve() not in imported or not fragment:
                failures.append(str(exc))
    assert not failures, failures
    assert loaded >= len(files) - len(imported)
