"""The symbolic engine's time limit counts from the variable order on and reaches into the building of the
relations (each event, each union, each pair of guards, each value pair of an arithmetic operator), with a fake
clock; and the command line exits with status 3."""
from __future__ import annotations

import sys

import pytest

from symsup import symbolic
from symsup.cif import load
from symsup.cli import main
from symsup.errors import BudgetExceeded
from symsup.examples.textbook import small_factory_chain
from symsup.io.gen import write_gen
from symsup.symbolic import fixpoints, relations
from symsup.symbolic.backend import make_backend
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.ordering import variable_order
from symsup.symbolic.relations import Relations, balanced, check_determinism

COUNTERS = """\
controllable inc_x, inc_y, move;
uncontrollable reset;
plant automaton p:
  disc int[0..30] x = 0;
  disc int[0..30] y = 0;
  location: initial; marked;
    edge inc_x when x < 30 do x := x + 1;
    edge inc_y when y < 30 do y := y + 1;
    edge move when x < 10 do y := 0;
    edge move when x >= 10 do y := 30;
    edge reset when x + y > 50 do x := 0, y := 0;
end
"""


class FakeClock:
    """``time`` for the budget: ``perf_counter()`` reads ``now``, which moves only when a test says so."""

    def __init__(self) -> None:
        self.now = 0.0

    def perf_counter(self) -> float:
        return self.now


class Stop(Exception):
    pass


def stop_after(calls: int):
    """A check that raises :class:`Stop` once it has been called ``calls`` times before; and its call count."""
    count: list[int] = []

    def check() -> None:
        if len(count) >= calls:
            raise Stop
        count.append(1)
    return check, count


@pytest.fixture
def clock(monkeypatch) -> FakeClock:
    fake = FakeClock()
    monkeypatch.setattr(symbolic, "time", fake)  # the start of the run
    monkeypatch.setattr(fixpoints, "time", fake)  # the budget
    return fake


@pytest.fixture
def counters(tmp_path):
    path = tmp_path / "counters.cif"
    path.write_text(COUNTERS)
    return load(path).efa


def bound(efa):
    enc = Encoding(efa, variable_order(efa, "model"))
    b = make_backend("autoref", enc.variables)
    enc.bind(b)
    return enc, b


def test_the_variable_order_counts(monkeypatch, clock):
    order = symbolic.variable_order

    def slow_order(*args):
        clock.now += 10
        return order(*args)
    monkeypatch.setattr(symbolic, "variable_order", slow_order)
    with pytest.raises(BudgetExceeded, match="^time limit of 5 s exceeded during encoding"):
        symbolic.synthesize(small_factory_chain(2, 1), time_limit=5)


def test_relations_stop_at_the_next_event(monkeypatch):
    efa = small_factory_chain(2, 1).efa
    built: list[int] = []
    event = Relations._event
    monkeypatch.setattr(Relations, "_event", lambda *args: built.append(1) or event(*args))
    check, _ = stop_after(2)
    with pytest.raises(Stop):
        Relations(efa, *bound(efa), check)
    assert len(built) == 2 < len(efa.events)


def test_every_union_checks_between_operations(monkeypatch, counters):
    check, _ = stop_after(10 ** 9)
    unions: list[tuple[int, bool]] = []
    union = relations.balanced

    def spy(b, nodes, op, given=None):
        unions.append((len(nodes), given is check))
        return union(b, nodes, op, given or (lambda: None))
    monkeypatch.setattr(relations, "balanced", spy)
    Relations(counters, *bound(counters), check)
    # the initial predicate (x = 0, y = 0), the marked one (no conjunct), the bad states (a part per event), the
    # clusters {inc_x, inc_y, move} and {reset}: each union with the budget's check
    assert unions == [(2, True), (0, True), (4, True), (3, True), (1, True)]


def test_balanced_checks_before_each_operation(counters):
    enc, b = bound(counters)
    nodes = [enc.code(0, v) for v in range(5)]
    check, count = stop_after(10 ** 9)
    assert balanced(b, nodes, "or", check) == balanced(b, nodes, "or")
    assert len(count) == 4
    with pytest.raises(Stop):
        balanced(b, nodes, "or", stop_after(3)[0])


def test_determinism_checks_each_pair_of_guards(counters):
    enc, b = bound(counters)
    check_determinism(counters, enc, b)  # the two move edges do not overlap
    with pytest.raises(Stop):
        check_determinism(counters, enc, b, stop_after(0)[0])


def guard(efa, event: str):
    return next(e.guard for e in efa.automata[0].edges if efa.events[e.event][0] == event)


@pytest.mark.parametrize("part", ["comparison", "arithmetic"])
def test_operators_check_each_value(counters, part):
    enc, b = bound(counters)
    expr = guard(counters, "inc_x") if part == "comparison" else guard(counters, "reset").args[0]  # x < 30, x + y
    enc.bind(b, stop_after(5)[0])
    with pytest.raises(Stop):
        enc.partition(expr)  # 31 values of x


def test_relations_check_everywhere(counters):
    callers: set[str] = set()

    def check() -> None:
        callers.add(sys._getframe(1).f_code.co_name)
    Relations(counters, *bound(counters), check)
    assert callers == {"check_determinism", "__init__", "balanced"}  # the pairs of guards, each event, the unions


def test_setup_hands_the_budget_to_the_relations(monkeypatch, clock):
    event = Relations._event

    def late_event(*args):  # the limit passes while the relations are built
        clock.now += 10
        return event(*args)
    monkeypatch.setattr(Relations, "_event", late_event)
    with pytest.raises(BudgetExceeded, match="during encoding"):
        symbolic.setup(small_factory_chain(2, 1).efa, "autoref", "model", False, None, 5, None)


def test_setup_hands_the_budget_to_the_encoding(clock, counters):
    enc, _, _ = symbolic.setup(counters, "autoref", "model", False, None, 5, None)
    clock.now += 10
    with pytest.raises(BudgetExceeded, match="during encoding"):
        enc.pred(guard(counters, "reset"))


def test_command_line_exits_3(capsys, tmp_path):
    problem = small_factory_chain(3, 2)
    files = {}
    for role, automata in (("plant", problem.plants), ("spec", problem.specs)):
        files[role] = [str(tmp_path / f"{a.name}.gen") for a in automata]
        for a, f in zip(automata, files[role]):
            write_gen(a, f)
    code = main(["synth", "--plant", *files["plant"], "--spec", *files["spec"], "--method", "symbolic",
                 "--time-limit", "1e-9"])
    assert code == 3
    assert "symsup: time limit of 1e-09 s exceeded during " in capsys.readouterr().err
