"""The explicit supC fixpoint on hand-built product graphs: each pass's removals, the iterations, the progress
lines, the time checks and the final reach, all counted by hand."""
from __future__ import annotations

import time

import numpy as np
import pytest

from symsup.errors import BudgetExceeded
from symsup.explicit.budget import Budget
from symsup.explicit.fixpoint import reach, supremal
from symsup.explicit.graph import ProductGraph

C, U = 0, 1  # the events: c ∈ Σc, u ∈ Σu


def _graph(n: int, edges: list[tuple[int, int, int]], marked: list[int], bad: list[int] = (),
           initial: int = 0) -> ProductGraph:
    src, event, dst = (np.array(col, dtype=np.int64) for col in zip(*edges))
    return ProductGraph(num_states=n, initial=initial, src=src, event=event, dst=dst,
                        marked=np.isin(np.arange(n), marked), bad=np.isin(np.arange(n), bad),
                        controllable=np.array([True, False]))


def _ladder() -> ProductGraph:
    """0 initial, 1 and 6 marked.  Pass 1: 5 is blocking (nonblocking removes it) and 4 --u--> 5 (controllability
    removes 4).  Pass 2: 3 reached 1 only through 4, so it is blocking now, and 2 --u--> 3 goes with it.  Pass 3
    removes nothing.  6 is kept by the fixpoint but reached only through the removed 4, so the reach drops it."""
    return _graph(7, [(0, C, 2), (0, C, 1), (2, U, 3), (2, C, 1), (3, C, 4), (4, C, 1), (4, U, 5), (4, C, 6)],
                  marked=[1, 6])


def test_reach_follows_edges_from_every_source():
    src, dst = np.array([0, 1, 3, 4]), np.array([1, 2, 4, 3])
    assert reach(6, src, dst, np.zeros(6, dtype=bool)).tolist() == [False] * 6
    assert reach(6, src, dst, np.isin(np.arange(6), [0])).tolist() == [True, True, True, False, False, False]
    assert reach(6, src, dst, np.isin(np.arange(6), [1, 4])).tolist() == [False, True, True, True, True, False]
    assert reach(6, dst, src, np.isin(np.arange(6), [2, 5])).tolist() == [True, True, True, False, False, True]
    assert reach(3, np.array([], dtype=np.int64), np.array([], dtype=np.int64),
                 np.array([False, True, False])).tolist() == [False, True, False]


def test_fixpoint_passes_progress_and_final_reach():
    lines: list[str] = []
    stats: dict = {}
    keep = supremal(_ladder(), progress=lines.append, stats=stats)
    assert keep.dtype == bool and keep.tolist() == [True, True, False, False, False, False, False]
    assert stats == {"iterations": 3}
    assert lines == ["explicit fixpoint: iteration 1, 5 states left", "explicit fixpoint: iteration 2, 3 states left",
                     "explicit fixpoint: iteration 3, 3 states left"]
    assert supremal(_ladder()).tolist() == keep.tolist()  # progress and stats are optional


def test_fixpoint_without_the_initial_state_is_empty():
    """0 --u--> 1 (bad): controllability removes 0, so supC is empty although the marked 2 survives."""
    stats: dict = {}
    keep = supremal(_graph(3, [(0, U, 1), (0, C, 2), (2, C, 2)], marked=[2], bad=[1]), stats=stats)
    assert keep.dtype == bool and keep.tolist() == [False, False, False] and stats == {"iterations": 2}


def test_bad_states_are_removed_before_the_first_pass():
    """A bad state that is marked and reached by c only: the edge is cut, its source stays."""
    keep = supremal(_graph(3, [(0, C, 1), (0, C, 2), (1, C, 0)], marked=[0, 2], bad=[2]))
    assert keep.tolist() == [True, True, False]


class _CountingBudget(Budget):
    def __init__(self) -> None:
        super().__init__()
        self.checks: list[str] = []

    def check_time(self, during: str) -> None:
        self.checks.append(during)


def test_time_is_checked_in_every_pass_and_names_the_phase():
    budget = _CountingBudget()
    supremal(_ladder(), budget=budget)
    assert budget.checks.count("the supC fixpoint") == 3 and set(budget.checks) == {
        "the supC fixpoint", "the supC fixpoint (nonblocking)", "the supC fixpoint (controllability)",
        "the final reachability"}
    spent = Budget(time_limit=2.5)
    spent.deadline = time.monotonic() - 1.0
    with pytest.raises(BudgetExceeded) as info:
        supremal(_ladder(), budget=spent)
    assert str(info.value) == "explicit: time limit of 2.5 s exceeded during the supC fixpoint"
