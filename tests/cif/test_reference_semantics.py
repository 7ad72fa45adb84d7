"""CIF semantics construct by construct, against ESCET's language reference, on every engine (explicit,
symbolic-cudd, symbolic-autoref: ``tests/engines/engines.py``).

Every model is tiny and every expected number is worked out by hand from the reference pages in
``../shared/docs/cif/language-tutorial/`` (named at each group) and written down next to the model. The numbers
are the plant's reachable states (``plant_states``), the controlled-system states (``controlled_states``) and,
where a count alone could hide a swapped value, the exact controlled states.

Most probes are a *counter*: ``x`` starts at the value under test ``v`` and the controllable ``up`` raises it to
the top ``HI`` of its range, so the plant has ``HI - v + 1`` states: the count tells the value. Values that
depend on the state are probed with a *table*: ``n`` takes every value of its range initially (``in any``), one
controllable ``c`` computes ``y := e(n)`` and sets ``done``; the reachable states are ``(n, y0, false)`` and
``(n, e(n), true)``, so the states with ``done`` are the function table of ``e``.

Not covered, because ``docs/cif.md`` documents them as unsupported: ``div``/``mod`` by a non-positive value
(also in static computations), calls of functions on arguments that depend on the state, tuple-valued and partial
assignments in functions, conditional (``if``) updates.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from symsup.cif import load
from symsup.errors import InputError
from symsup.synthesis import plant_states

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engines"))  # as tests/engines/conftest.py does
from engines import ENGINES, Engine  # noqa: E402


@pytest.fixture(params=ENGINES, ids=[e.name for e in ENGINES])
def engine(request: pytest.FixtureRequest) -> Engine:
    return request.param


def run(engine: Engine, text: str, tmp_path: Path):
    """(model, plant states, supervisor) of the CIF ``text`` on ``engine``."""
    path = tmp_path / "m.cif"
    path.write_text(text)
    model = load(path)
    return model, plant_states(model, method=engine.method, **engine.options), engine.synthesize(model)


def rows(model, sup, *names: str) -> list[tuple[int, ...]]:
    """The controlled states projected on the variables ``names`` (enumerations as literal indices), sorted."""
    cols = [v.name for v in model.efa.variables]
    idx = [cols.index(n) for n in names]
    return sorted(tuple(int(r[i]) for i in idx) for r in sup.state_tuples().tolist())


def counter(value: str, lo: int, hi: int, decls: str = "", requirement: str = "") -> str:
    """``x`` in ``int[lo..hi]`` starts at ``value`` (an initial value; empty: the default) and ``up`` counts it
    up to ``hi``: ``hi - v + 1`` plant states for initial value ``v``."""
    init = f" = {value}" if value else ""
    return (f"controllable up;\n{decls}\nplant automaton p:\n  disc int[{lo}..{hi}] x{init};\n"
            f"  location: initial; marked;\n    edge up when x < {hi} do x := x + 1;\nend\n{requirement}\n")


def table(expr: str, n_type: str, y_type: str, decls: str = "", requirement: str = "") -> str:
    """The function table of ``expr`` over ``n``: ``y := expr`` once, from every initial ``n``."""
    return (f"controllable c;\n{decls}\nplant automaton p:\n  disc {n_type} n in any;\n  disc {y_type} y;\n"
            f"  disc bool done;\n  location: initial; marked;\n"
            f"    edge c when not done do y := {expr}, done := true;\nend\n{requirement}\n")


def done_rows(model, sup) -> dict[int, int]:
    """n -> y over the controlled states with ``done`` (the computed table)."""
    out = {}
    for n, y, done in rows(model, sup, "p.n", "p.y", "p.done"):
        if done:
            assert n not in out, (n, y, out)
            out[n] = y
    return out


# -- default initial values ---------------------------------------------------------------------------------------
# Reference: data/discvar-init.asciidoc ("the default value of its data type": int 0, bool false),
# values/ranged-integers.asciidoc ("disc int[3..7] x; ... The default value is not 0 but 3, as that is the value
# closest to 0 that is in the allowed range"), values/enumerations.asciidoc ("The default value of an
# enumeration type is its first literal"). Function variables are "very similar to discrete variables"
# (functions/internal-functions.asciidoc): the same defaults.
#
# counter without initial value, requirement invariant p.x < HI: up is controllable, so it is disabled at
# x = HI - 1; the controlled states are d .. HI - 1 (HI - d states), none when d = HI (the initial state is bad).
# (lo, hi, default d, plant states HI - d + 1, controlled states)
INT_DEFAULTS = [
    (0, 5, 0, 6, 5),      # 0 is the lower bound
    (-3, 3, 0, 4, 3),     # contains 0, does not start at 0: 0, not -3 (a lower-bound default gives 7 and 6)
    (2, 7, 2, 6, 5),      # excludes 0: the bound closest to 0 is the lower one
    (-7, -2, -2, 1, 0),   # excludes 0 from below: the upper bound -2 (a lower-bound default gives 6 and 5)
]


@pytest.mark.parametrize("site", ["disc", "function"])
@pytest.mark.parametrize("lo, hi, default, plant, controlled", INT_DEFAULTS)
def test_default_of_a_ranged_int(engine, tmp_path, site, lo, hi, default, plant, controlled) -> None:
    """The default of int[lo..hi] for a discrete variable (no initial value) and for a function variable
    (``func int[lo..hi] dflt(): int[lo..hi] v; return v; end``, the discrete variable set to ``dflt()``)."""
    if site == "disc":
        text = counter("", lo, hi, requirement=f"requirement invariant p.x < {hi};")
    else:
        text = counter("dflt()", lo, hi, f"func int[{lo}..{hi}] dflt(): int[{lo}..{hi}] v; return v; end",
                       f"requirement invariant p.x < {hi};")
    model, plant_count, sup = run(engine, text, tmp_path)
    assert (plant_count, sup.controlled_states) == (plant, controlled)
    if controlled:
        assert rows(model, sup, "p.x") == [(v,) for v in range(default, hi)]


# bool: up sets b; from false: {false, true}, 2 states (1 from true). Requirement "not p.b": up disabled at
# false, 1 controlled state (0 from true: the initial state is bad).
BOOL_TEXT = """controllable up;
{decls}
plant automaton p:
  disc bool b{init};
  location: initial; marked;
    edge up when not b do b := true;
end
requirement invariant not p.b;
"""
# enum E = A, B, C: up moves A -> B -> C; from A: 3 states (B: 2, C: 1). Requirement "p.e != C": up disabled
# at B, 2 controlled states (A, B).
ENUM_TEXT = """controllable up;
enum E = A, B, C;
{decls}
plant automaton p:
  disc E e{init};
  location: initial; marked;
    edge up when e = A do e := B;
    edge up when e = B do e := C;
end
requirement invariant p.e != C;
"""


@pytest.mark.parametrize("site", ["disc", "function"])
def test_default_of_bool_is_false(engine, tmp_path, site) -> None:
    decls, init = ("", "") if site == "disc" else ("func bool dflt(): bool v; return v; end", " = dflt()")
    model, plant_count, sup = run(engine, BOOL_TEXT.format(decls=decls, init=init), tmp_path)
    assert (plant_count, sup.controlled_states) == (2, 1)
    assert rows(model, sup, "p.b") == [(0,)]


@pytest.mark.parametrize("site", ["disc", "function"])
def test_default_of_an_enumeration_is_its_first_literal(engine, tmp_path, site) -> None:
    decls, init = ("", "") if site == "disc" else ("func E dflt(): E v; return v; end", " = dflt()")
    model, plant_count, sup = run(engine, ENUM_TEXT.format(decls=decls, init=init), tmp_path)
    assert (plant_count, sup.controlled_states) == (3, 2)
    assert rows(model, sup, "p.e") == [(0,), (1,)]  # A, B


# -- if / elif / elif / else ------------------------------------------------------------------------------------
# Reference: values/if-and-switch.asciidoc ("The if and elif alternatives are considered in order. The first
# alternative that has a guard that holds determines what value is produced"; "any number of elif parts") and
# functions/statements.asciidoc (the if statement; "the if statement can be partial ... does not need an else").
# The conditions overlap on purpose: n >= 6 implies n >= 4 implies n >= 2, so taking the last matching branch,
# reading the elifs in another order, or looking at only the first elif changes the value.
IF_RETURN = """func int branch(int n):
  if n >= 6:
    return 1;
  elif n >= 4:
    return 2;
  elif n >= 2:
    return 3;
  elif n = 1:
    return 4;
  else
    return 5;
  end
end"""
IF_EXPR = """func int branch(int n):
  return if n >= 6: 1 elif n >= 4: 2 elif n >= 2: 3 elif n = 1: 4 else 5 end;
end"""
# No else: for n = 0 no branch is taken and r keeps 9; the statement after the if runs in every case.
IF_ASSIGN = """func int branch(int n):
  int r = 9;
  if n >= 6:
    r := 1;
  elif n >= 4:
    r := 2;
  elif n >= 2:
    r := 3;
  elif n = 1:
    r := 4;
  end
  return r;
end"""
# n: branch(n) for IF_RETURN and IF_EXPR (n = 7 and 6 satisfy the first three conditions, 5 and 4 the second
# and third, 3 and 2 the third, 1 only the fourth, 0 none)
BRANCH = {0: 5, 1: 4, 2: 3, 3: 3, 4: 2, 5: 2, 6: 1, 7: 1}
BRANCH_NO_ELSE = {**BRANCH, 0: 9}


def branch_counts(v: int) -> tuple[int, int]:
    """counter(branch(n), 0..9) with requirement p.x != 5: plant 10 - v states; controlled v .. 4 (5 - v
    states) for v < 5, none for v = 5, {9} for v = 9."""
    return 10 - v, {1: 4, 2: 3, 3: 2, 4: 1, 5: 0, 9: 1}[v]


@pytest.mark.parametrize("form, function, expected", [
    ("statements", IF_RETURN, BRANCH), ("expression", IF_EXPR, BRANCH), ("no else", IF_ASSIGN, BRANCH_NO_ELSE)])
@pytest.mark.parametrize("n", sorted(BRANCH))
def test_if_elif_chain_in_a_function(engine, tmp_path, form, function, expected, n) -> None:
    """The first branch whose condition holds, in the order written, for every n (every branch is reached)."""
    v = expected[n]
    model, plant_count, sup = run(engine, counter(f"branch({n})", 0, 9, function, "requirement invariant p.x != 5;"),
                                  tmp_path)
    assert (plant_count, sup.controlled_states) == branch_counts(v), (form, n, v)


def test_if_elif_chain_on_the_state(engine, tmp_path) -> None:
    """The same chain as an if expression over a state variable, evaluated by the engine: n in 0..7 and y := the
    branch, 16 plant states; requirement p.y != 3 disables c at n = 2 and 3: 14 controlled states. (Taking the
    last matching branch would give 3 for n = 2..7: 10 controlled states.)"""
    chain = "if n >= 6: 1 elif n >= 4: 2 elif n >= 2: 3 elif n = 1: 4 else 5 end"
    model, plant_count, sup = run(engine, table(chain, "int[0..7]", "int[0..5]",
                                                requirement="requirement invariant p.y != 3;"), tmp_path)
    assert (plant_count, sup.controlled_states) == (16, 14)
    assert done_rows(model, sup) == {n: v for n, v in BRANCH.items() if v != 3}


# -- switch -------------------------------------------------------------------------------------------------------
# Reference: values/if-and-switch.asciidoc: "If the value of m matches one of the cases, the switch expression
# will produce the corresponding value ... If none of the cases match, the value of the else case is taken";
# without else "the ... cases together already cover all possible" values.
SPEED = "switch n: case ON1: 5 case ON2: 10 case ON3: 15 else 0 end"


def test_switch_with_else_on_an_enumeration(engine, tmp_path) -> None:
    """The reference's rotary switch: OFF, ON1, ON2, ON3, DISCONNECTED -> 0, 5, 10, 15, 0 (else twice). 5 x 2 = 10
    plant states; requirement "not done or y != 0" disables c at OFF and DISCONNECTED: 8 controlled states."""
    model, plant_count, sup = run(engine, table(SPEED, "mode", "int[0..15]",
                                                "enum mode = OFF, ON1, ON2, ON3, DISCONNECTED;",
                                                "requirement invariant not p.done or p.y != 0;"), tmp_path)
    assert (plant_count, sup.controlled_states) == (10, 8)
    assert done_rows(model, sup) == {1: 5, 2: 10, 3: 15}
    model, plant_count, sup = run(engine, table(SPEED, "mode", "int[0..15]",
                                                "enum mode = OFF, ON1, ON2, ON3, DISCONNECTED;"), tmp_path)
    assert (plant_count, sup.controlled_states) == (10, 10)
    assert done_rows(model, sup) == {0: 0, 1: 5, 2: 10, 3: 15, 4: 0}


def test_switch_without_else_on_a_ranged_int(engine, tmp_path) -> None:
    """Cases 0..3 cover int[0..3]: 0, 1, 2, 3 -> 7, 2, 9, 4 (the last case is a case like the others). 8 plant
    states; requirement "not done or y > 3" disables c at n = 1 only: 7 controlled states."""
    expr = "switch n: case 0: 7 case 1: 2 case 2: 9 case 3: 4 end"
    model, plant_count, sup = run(engine, table(expr, "int[0..3]", "int[0..9]",
                                                requirement="requirement invariant not p.done or p.y > 3;"), tmp_path)
    assert (plant_count, sup.controlled_states) == (8, 7)
    assert done_rows(model, sup) == {0: 7, 2: 9, 3: 4}
    model, plant_count, sup = run(engine, table(expr, "int[0..3]", "int[0..9]"), tmp_path)
    assert (plant_count, sup.controlled_states) == (8, 8)
    assert done_rows(model, sup) == {0: 7, 1: 2, 2: 9, 3: 4}


SWITCH_FUNCTIONS = """func int sw(int n):
  return switch n: case 1: 2 case 3: 4 case 5: 6 else 8 end;
end
func int sb(bool b):
  return switch b: case true: 3 case false: 6 end;
end"""


@pytest.mark.parametrize("call, v", [("sw(0)", 8), ("sw(1)", 2), ("sw(3)", 4), ("sw(5)", 6), ("sw(6)", 8),
                                     ("sb(true)", 3), ("sb(false)", 6)])
def test_switch_computed_statically(engine, tmp_path, call, v) -> None:
    """Switches with and without else in functions, on constants: counter(v, 0..9) has 10 - v states."""
    model, plant_count, sup = run(engine, counter(call, 0, 9, SWITCH_FUNCTIONS), tmp_path)
    assert plant_count == sup.controlled_states == 10 - v
    assert rows(model, sup, "p.x")[0] == (v,)


def test_switch_on_an_automaton(engine, tmp_path) -> None:
    """The reference's controller: acc = 5, -3, 0 in accelerate, decelerate, steady; go cycles the locations and
    sets q.a := acc of the source location. From (accelerate, 5): (decelerate, 5), (steady, -3),
    (accelerate, 0), then (decelerate, 5) again: 4 states."""
    text = """controllable go;
plant automaton ctl:
  location accelerate: initial; marked; edge go goto decelerate;
  location decelerate: marked; edge go goto steady;
  location steady: marked; edge go goto accelerate;
end
alg int acc = switch ctl: case accelerate: 5 case decelerate: -3 case steady: 0 end;
plant automaton q:
  disc int[-3..5] a = 5;
  location: initial; marked; edge go do a := acc;
end
"""
    model, plant_count, sup = run(engine, text, tmp_path)
    assert (plant_count, sup.controlled_states) == (4, 4)
    assert rows(model, sup, "ctl", "q.a") == [(0, 0), (0, 5), (1, 5), (2, -3)]


def test_switch_on_an_automaton_with_else_paths_and_instances(engine, tmp_path) -> None:
    """A case key names a location of the automaton, also where an outer declaration has the same name (the
    constant ``steady``) and as a path (``ctl.decelerate``); else takes the other locations. From
    (accelerate, 9): a := 3 (else), 1 (decelerate), 2 (steady) of the source location: (decelerate, 3),
    (steady, 1), (accelerate, 2), then (decelerate, 3) again: 4 states."""
    text = """controllable go;
const int steady = 7;
plant automaton ctl:
  location accelerate: initial; marked; edge go goto decelerate;
  location decelerate: marked; edge go goto steady;
  location steady: marked; edge go goto accelerate;
end
plant automaton q:
  disc int[0..9] a = 9;
  location: initial; marked;
    edge go do a := switch ctl: case ctl.decelerate: 1 case steady: 2 else 3 end;
end
"""
    model, plant_count, sup = run(engine, text, tmp_path)
    assert (plant_count, sup.controlled_states) == (4, 4)
    assert rows(model, sup, "ctl", "q.a") == [(0, 2), (0, 9), (1, 3), (2, 1)]


SWITCH_ON_AN_INSTANCE = """controllable go;
plant automaton def Toggle():
  location off: initial; marked; edge go goto on;
  location on: marked; edge go goto off;
end
t: Toggle();
plant automaton r:
  disc int[0..3] n = 0;
  location: initial; marked;
    edge go when (switch t: case off: n < 3 else true end) do n := n + switch t: case off: 1 case on: 0 end;
end
"""


def test_switch_on_an_instantiated_automaton_in_guards_and_requirements(engine, tmp_path) -> None:
    """The instance ``t`` toggles off/on with go; r.n counts the go's taken in off, and the guard stops the 4th:
    (off, 0), (on, 1), (off, 1), (on, 2), (off, 2), (on, 3), (off, 3): 7 states. The requirement "in on, n != 2"
    (a switch in a state predicate) makes the controllable go from (off, 1) unsafe: 3 controlled states."""
    model, plant_count, sup = run(engine, SWITCH_ON_AN_INSTANCE, tmp_path)
    assert (plant_count, sup.controlled_states) == (7, 7)
    assert rows(model, sup, "t", "r.n") == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 1), (1, 2), (1, 3)]
    model, plant_count, sup = run(engine, SWITCH_ON_AN_INSTANCE + "requirement invariant switch t: case on: r.n != 2 "
                                  "else true end;\n", tmp_path)
    assert (plant_count, sup.controlled_states) == (7, 3)
    assert rows(model, sup, "t", "r.n") == [(0, 0), (0, 1), (1, 1)]


@pytest.mark.parametrize("switch, message", [
    ("switch ctl: case 1: 5 else 0 end", "switch case is not a location of automaton 'ctl'"),
    ("switch ctl: case other.there: 5 else 0 end", "switch case is not a location of automaton 'ctl'"),
    ("switch ctl: case nowhere: 5 else 0 end", "switch case is not a location of automaton 'ctl'"),
    ("switch g: case here: 5 else 0 end", "cannot switch on 'g': a group, not a value or an automaton"),
])
def test_switch_on_an_automaton_rejects_other_cases(tmp_path, switch, message) -> None:
    """The cases of a switch on an automaton are its locations; a group is neither a value nor an automaton."""
    path = tmp_path / "m.cif"
    path.write_text(f"""controllable go;
plant automaton ctl:
  location here: initial; marked; edge go goto there;
  location there: marked; edge go goto here;
end
plant automaton other:
  location here: initial; marked;
  location there: marked;
end
group g:
end
alg int v = {switch};
""")
    with pytest.raises(InputError, match=re.escape(message)):
        load(path)


# -- div and mod --------------------------------------------------------------------------------------------------
# Reference: values/integers.asciidoc: "9 div 4 // 2 (... 4 fits at most two whole times in 9)", "9 mod 4 // 1
# (the remainder of 9 div 4)". The pages do not spell out negative operands; ESCET evaluates CIF's div and mod
# as Java's / and % (CifMath): div truncates toward zero and mod is x - y * (x div y), with the sign of x:
# -7 div 3 = -2, -7 mod 3 = -1. Floor semantics would give -3 and 2. By ESCET's datasynth page (and
# docs/cif.md) the divisor must be a positive value that can be computed statically.
#
# x: (x div 3, x mod 3), x in int[-7..7], written out by hand
DIV3 = {-7: (-2, -1), -6: (-2, 0), -5: (-1, -2), -4: (-1, -1), -3: (-1, 0), -2: (0, -2), -1: (0, -1), 0: (0, 0),
        1: (0, 1), 2: (0, 2), 3: (1, 0), 4: (1, 1), 5: (1, 2), 6: (2, 0), 7: (2, 1)}
# x div 7 and x mod 7 on int[-7..7]: the bounds are the only non-zero quotients, and leave no remainder;
# every other x has quotient 0 and remainder x itself (negative for negative x)
DIV7 = {-7: (-1, 0), -6: (0, -6), -5: (0, -5), -4: (0, -4), -3: (0, -3), -2: (0, -2), -1: (0, -1), 0: (0, 0),
        1: (0, 1), 2: (0, 2), 3: (0, 3), 4: (0, 4), 5: (0, 5), 6: (0, 6), 7: (1, 0)}
DIVMOD_TEXT = """controllable c;
plant automaton p:
  disc int[-7..7] x in any;
  disc int[{qlo}..{qhi}] q;
  disc int[{rlo}..{rhi}] r;
  disc bool done;
  location: initial; marked;
    edge c when not done do q := x div {d}, r := x mod {d}, done := true;
end
{requirement}
"""


@pytest.mark.parametrize("d, expected, ranges", [(3, DIV3, (-2, 2, -2, 2)), (7, DIV7, (-1, 1, -6, 6))],
                         ids=["div3", "div7"])
def test_div_and_mod_on_the_state(engine, tmp_path, d, expected, ranges) -> None:
    """x div d and x mod d for every x of int[-7..7], the ranges of q and r exactly the values the table takes
    (so a wrong sign leaves a range, and the edge with it). 15 x 2 = 30 plant states. Requirement "not done or
    r >= 0" disables c where x mod d < 0: the negative x but the multiples of d (d = 3: -7, -5, -4, -2, -1, 5
    of them: 25 controlled states; d = 7: -6 .. -1, 6 of them: 24)."""
    qlo, qhi, rlo, rhi = ranges
    text = DIVMOD_TEXT.format(qlo=qlo, qhi=qhi, rlo=rlo, rhi=rhi, d=d, requirement="")
    model, plant_count, sup = run(engine, text, tmp_path)
    assert (plant_count, sup.controlled_states) == (30, 30)
    got = {x: (q, r) for x, q, r, done in rows(model, sup, "p.x", "p.q", "p.r", "p.done") if done}
    assert got == expected
    text = DIVMOD_TEXT.format(qlo=qlo, qhi=qhi, rlo=rlo, rhi=rhi, d=d,
                              requirement="requirement invariant not p.done or p.r >= 0;")
    model, plant_count, sup = run(engine, text, tmp_path)
    assert (plant_count, sup.controlled_states) == (30, {3: 25, 7: 24}[d])


@pytest.mark.parametrize("expr, v", [
    ("9 div 4", 2), ("9 mod 4", 1),  # the reference's own examples
    ("-7 div 2", -3), ("-7 mod 2", -1), ("-6 div 3", -2), ("-6 mod 3", 0), ("-1 div 5", 0), ("-1 mod 5", -1),
    ("-(7 div 2)", -3), ("(-7) mod 7", 0),
])
def test_div_and_mod_computed_statically(engine, tmp_path, expr, v) -> None:
    """Constant operands, folded at load time: counter(v, -9..9) has 9 - v + 1 = 10 - v plant states."""
    model, plant_count, sup = run(engine, counter(expr, -9, 9), tmp_path)
    assert plant_count == sup.controlled_states == 10 - v
    assert rows(model, sup, "p.x")[0] == (v,)


@pytest.mark.parametrize("expr, v", [
    ("-2147483648 div 2", -1073741824),    # |INT_MIN| // 2 = 1073741824, negated
    ("-2147483648 mod 2147483647", -1),    # quotient -1 (toward zero), -2147483648 + 2147483647
    ("2147483647 div 2147483647", 1), ("2147483647 mod 2", 1), ("-2147483647 mod 2", -1),
])
def test_div_and_mod_at_the_bounds_of_int(engine, tmp_path, expr, v) -> None:
    """At the bounds of CIF's 32-bit int: x in int[v..v+2] starts at the value (a wrong one is out of range, or
    leaves 2 states or fewer): 3 states."""
    model, plant_count, sup = run(engine, counter(expr, v, v + 2), tmp_path)
    assert plant_count == sup.controlled_states == 3
    assert rows(model, sup, "p.x") == [(v,), (v + 1,), (v + 2,)]


# -- while, break, continue, recursion (docs/cif.md lists them as supported in internal functions) -------------
# Reference: functions/statements.asciidoc: while repeats its body as long as the condition holds; break "jumps
# out" of the (innermost) while, continue "jumps over the remaining statements in the body" to the next
# iteration.
LOOPS = """func int odd_sum(int n):
  int i;
  int s;
  while true:
    i := i + 1;
    if i > n:
      break;
    end
    if i mod 2 = 0:
      continue;
    end
    s := s + i;
  end
  return s;
end
func int pairs(int n):
  int i;
  int j;
  int c;
  while i < n:
    j := 0;
    while true:
      if j >= i:
        break;
      end
      c := c + 1;
      j := j + 1;
    end
    i := i + 1;
  end
  return c;
end
func int fact(int n):
  if n <= 1:
    return 1;
  end
  return n * fact(n - 1);
end
func int swap(int a; int b):
  int x = a;
  int y = b;
  x, y := y, x;
  return 10 * x + y;
end"""


@pytest.mark.parametrize("call, v", [
    ("odd_sum(0)", 0), ("odd_sum(1)", 1), ("odd_sum(5)", 9), ("odd_sum(6)", 9),  # 1 + 3 + 5; 6 is skipped
    ("pairs(0)", 0), ("pairs(1)", 0), ("pairs(4)", 6),  # 0 + 1 + 2 + 3: the inner break leaves the inner loop
    ("fact(1)", 1), ("fact(4)", 24),
    ("swap(1, 2)", 21),  # x, y := y, x reads both old values
])
def test_loops_and_recursion_in_functions(engine, tmp_path, call, v) -> None:
    """counter(v, 0..30): 31 - v states."""
    model, plant_count, sup = run(engine, counter(call, 0, 30, LOOPS), tmp_path)
    assert plant_count == sup.controlled_states == 31 - v
    assert rows(model, sup, "p.x")[0] == (v,)


def test_assignment_to_a_parameter(engine, tmp_path) -> None:
    """inc(2) = 3 (the parameter is changed inside the function only): counter(3, 0..9), 7 states."""
    model, plant_count, sup = run(engine, counter("inc(2)", 0, 9, "func int inc(int n): n := n + 1; return n; end"),
                                  tmp_path)
    assert plant_count == sup.controlled_states == 7


PARAMETERS = """func int count_down(int n):
  while n > 0:
    n := n - 1;
  end
  return n;
end
func int keep(int n):
  int m = count_down(n);
  return n + m;
end
func int twice(int n):
  n := n + n;
  return n;
end
func int shift(int a; int b):
  a, b := b, a + b;
  return 10 * a + b;
end"""


@pytest.mark.parametrize("call, v", [
    ("count_down(5)", 0),
    ("keep(4)", 4),  # count_down's n is its own: the caller's n stays 4 (and m is 0)
    ("twice(twice(3))", 12),
    ("shift(1, 2)", 23),  # a, b := b, a + b reads the old a
])
def test_parameters_are_assignable_in_the_body(engine, tmp_path, call, v) -> None:
    """functions/statements.asciidoc: parameters are assignable like local variables, with effect inside the
    function only. counter(v, 0..30): 31 - v states."""
    model, plant_count, sup = run(engine, counter(call, 0, 30, PARAMETERS), tmp_path)
    assert plant_count == sup.controlled_states == 31 - v
    assert rows(model, sup, "p.x")[0] == (v,)


def test_assignment_to_a_parameter_keeps_its_type(tmp_path) -> None:
    """A parameter keeps its declared type: a value out of its range is an error, as for a local variable."""
    path = tmp_path / "m.cif"
    path.write_text(counter("f(1)", 0, 9, "func int f(int[0..3] n): n := n + 5; return n; end"))
    with pytest.raises(InputError, match=re.escape("value for 'n' 6 is out of range")):
        load(path)
