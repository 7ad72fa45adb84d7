"""The explicit engine's time limit reaches into every long phase: with a fake clock that jumps past the
deadline at a chosen point, each phase raises BudgetExceeded (naming itself) at its next check point instead of
running on; and the command line exits with status 3."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from symsup.cli import main
from symsup.cif import load
from symsup.errors import BudgetExceeded
from symsup.examples.textbook import small_factory_chain
from symsup.examples.towers import cat_mouse_tower
from symsup.explicit import budget as budget_module
from symsup.explicit import fixpoint, statespace, synthesis
from symsup.explicit.budget import Budget
from symsup.explicit.statespace import StateSpace
from symsup.explicit.step import Stepper
from symsup.io.gen import write_gen

COUNTERS = """\
controllable inc_x, inc_y;
uncontrollable reset;
plant automaton p:
  disc int[0..30] x = 0;
  disc int[0..30] y = 0;
  location: initial; marked;
    edge inc_x when x < 30 do x := x + 1;
    edge inc_y when y < 30 do y := y + 1;
    edge reset when x + y > 50 do x := 0, y := 0;
end
"""


class FakeClock:
    """The budget's ``time``: ``monotonic()`` reads ``now``, which moves only when a test says so."""

    def __init__(self) -> None:
        self.now = 0.0

    def monotonic(self) -> float:
        return self.now

    def expire(self) -> None:
        self.now += 1e6


@pytest.fixture
def clock(monkeypatch) -> FakeClock:
    fake = FakeClock()
    monkeypatch.setattr(budget_module, "time", fake)
    return fake


def expire_on(monkeypatch, clock: FakeClock, owner: object, name: str, call: int = 1, after: bool = False
              ) -> list[int]:
    """Replace ``owner.name`` by a wrapper that expires the clock on its ``call``-th call (``after``: once that
    call has returned); returns the list the wrapper counts its calls in."""
    original = getattr(owner, name)
    calls: list[int] = []

    def wrapper(*args, **kwargs):
        calls.append(1)
        if len(calls) == call and not after:
            clock.expire()
        out = original(*args, **kwargs)
        if len(calls) == call and after:
            clock.expire()
        return out
    monkeypatch.setattr(owner, name, wrapper)
    return calls


def raises_during(phase: str):
    return pytest.raises(BudgetExceeded, match=f"^explicit: time limit of 5 s exceeded during {phase}$")


@pytest.fixture
def small_blocks(monkeypatch) -> None:
    """Blocks of 16 states: the factory's enumeration takes hundreds of them."""
    monkeypatch.setattr(statespace, "CHUNK", 16)
    monkeypatch.setattr(statespace, "MIN_BLOCK", 16)


# -- the enumeration ------------------------------------------------------------------------------------------------
def test_initial_states(clock):
    budget = Budget(time_limit=5)
    clock.expire()
    with raises_during("the initial states"):
        StateSpace(small_factory_chain(3, 2).efa, budget)


def test_enumeration_stops_at_the_next_block(monkeypatch, clock, small_blocks):
    calls = expire_on(monkeypatch, clock, Stepper, "expand", call=3)
    with raises_during("the enumeration"):
        StateSpace(small_factory_chain(3, 2).efa, Budget(time_limit=5))
    assert len(calls) == 3


def test_expansion_stops_at_the_next_general_event(monkeypatch, clock, tmp_path):
    path = tmp_path / "counters.cif"
    path.write_text(COUNTERS)
    efa = load(path).efa
    assert len(StateSpace(efa).stepper.general) == 3  # every event on the general path
    calls = expire_on(monkeypatch, clock, Stepper, "_choices")
    with raises_during("the enumeration"):
        StateSpace(efa, Budget(time_limit=5))
    assert len(calls) == 1


def test_lists_joined_after_the_last_block(monkeypatch, clock):
    efa = small_factory_chain(3, 2).efa
    blocks: list[int] = []
    original = Stepper.expand
    monkeypatch.setattr(Stepper, "expand", lambda *args: blocks.append(1) or original(*args))
    StateSpace(efa)
    monkeypatch.setattr(Stepper, "expand", original)
    expire_on(monkeypatch, clock, Stepper, "expand", call=len(blocks), after=True)  # no block check follows
    with raises_during("the enumeration"):
        StateSpace(efa, Budget(time_limit=5))


def test_product_graph(clock):
    space = StateSpace(small_factory_chain(3, 2).efa, Budget(time_limit=5))
    clock.expire()
    with raises_during("the product graph"):
        space.graph()


def test_blocks_follow_the_work_per_state():
    assert statespace.block_size(0, 10, 0, 0) == statespace.MIN_BLOCK  # the first block
    assert statespace.block_size(0, 10, 5000, 0) == 5000  # at most what the estimate was measured on
    assert statespace.block_size(0, 10, 10 ** 6, 10 ** 6) == statespace.CHUNK
    assert statespace.block_size(1000, 64, 10 ** 6, 10 ** 8) == statespace.BLOCK_CELLS // (1000 + 6400)


# -- the fixpoint -----------------------------------------------------------------------------------------------------
@pytest.fixture
def graph():
    return StateSpace(small_factory_chain(3, 2).efa).graph(root=False)


def test_fixpoint_iteration(clock, graph):
    budget = Budget(time_limit=5)
    clock.expire()
    with raises_during("the supC fixpoint"):
        fixpoint.supremal(graph, budget=budget)


@pytest.mark.parametrize("call, phase", [(1, "the supC fixpoint \\(nonblocking\\)"),
                                         (2, "the supC fixpoint \\(controllability\\)")])
def test_fixpoint_passes(monkeypatch, clock, graph, call, phase):
    expire_on(monkeypatch, clock, fixpoint, "reach", call=call)
    with raises_during(phase):
        fixpoint.supremal(graph, budget=Budget(time_limit=5))


def test_final_reach(clock, graph):
    lines: list[str] = []
    fixpoint.supremal(graph, progress=lines.append)
    budget = Budget(time_limit=5)

    def progress(line: str) -> None:  # after the last pass
        if line == lines[-1]:
            clock.expire()
    with raises_during("the final reachability"):
        fixpoint.supremal(graph, progress=progress, budget=budget)


@pytest.mark.parametrize("within, before", [(None, []), (np.array([True, True, True]), ["check"])],
                         ids=["everywhere", "within"])
def test_reach_checks_before_each_step(monkeypatch, within, before):
    steps: list[str] = []
    for name in ("csr_matrix", "breadth_first_order"):
        original = getattr(fixpoint, name)
        monkeypatch.setattr(fixpoint, name, lambda *a, _f=original, _n=name, **k: steps.append(_n) or _f(*a, **k))
    src, dst = np.array([0, 1]), np.array([1, 2])
    out = fixpoint.reach(3, src, dst, np.array([True, False, False]), within, lambda: steps.append("check"))
    assert out.tolist() == [True, True, True]
    assert steps == before + ["check", "check", "csr_matrix", "check", "breadth_first_order"]


# -- after the fixpoint ---------------------------------------------------------------------------------------------
def test_supervisor_extraction(monkeypatch, clock):
    expire_on(monkeypatch, clock, synthesis, "supremal", after=True)
    with raises_during("the supervisor"):
        synthesis.synthesize(small_factory_chain(3, 2), time_limit=5)


def test_plant_count(monkeypatch, clock):
    p = cat_mouse_tower(2, 1)
    free = dataclasses.replace(p.efa, initial=p.efa.initial[:len(p.plants)])  # requirement states vary
    expire_on(monkeypatch, clock, synthesis, "StateSpace", after=True)
    with raises_during("the plant count"):
        synthesis.plant_states(free, time_limit=5)


# -- the command line -------------------------------------------------------------------------------------------------
def test_command_line_exits_3(capsys, tmp_path):
    problem = small_factory_chain(3, 2)
    files = {}
    for role, automata in (("plant", problem.plants), ("spec", problem.specs)):
        files[role] = [str(tmp_path / f"{a.name}.gen") for a in automata]
        for a, f in zip(automata, files[role]):
            write_gen(a, f)
    code = main(["synth", "--plant", *files["plant"], "--spec", *files["spec"], "--method", "explicit",
                 "--time-limit", "1e-9"])
    assert code == 3
    assert "symsup: explicit: time limit of 1e-09 s exceeded during " in capsys.readouterr().err
