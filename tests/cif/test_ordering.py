"""Static variable orders of the CIF encoding: valid permutations, no effect on the results; failed runs free
their BDD nodes before the manager."""
from __future__ import annotations

import gc
import sys

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.symbolic.ordering import ORDERS, hyperedges, model_order, variable_order
from symsup.errors import BudgetExceeded, InputError

MODEL = "dining_philosophers/dining_philosophers.cif"


@pytest.mark.parametrize("order", ORDERS)
def test_orders_are_permutations(order: str, benchmarks) -> None:
    efa = load(benchmarks / MODEL).efa
    got = variable_order(efa, order)
    assert sorted(got) == list(range(len(efa.variables)))
    assert all(h and h <= set(got) for h in hyperedges(efa))
    if order == "model":
        assert got == model_order(efa)


def test_unknown_order(benchmarks) -> None:
    with pytest.raises(InputError, match="order: 'nope' is not one of"):
        synthesize(load(benchmarks / MODEL), order="nope")


@pytest.mark.parametrize("reorder", [False, True])
def test_orders_agree_on_benchmark(reorder: bool, benchmarks) -> None:
    model = load(benchmarks / MODEL)
    got = {o: synthesize(model, order=o, reorder=reorder).controlled_states for o in ORDERS}
    assert len(set(got.values())) == 1, got


def test_failed_run_frees_nodes_before_manager(benchmarks, monkeypatch: pytest.MonkeyPatch) -> None:
    """A caller that keeps the exception (a frame ↔ traceback cycle) must not leave the BDD manager to the cycle
    collector together with live nodes (dd: "Still N nodes referenced upon shutdown")."""
    unraisable = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)
    model = load(benchmarks / MODEL)

    def fail() -> None:
        try:
            synthesize(model, max_nodes=1)
        except BudgetExceeded as exc:
            kept = exc  # noqa: F841  (the frame now references its own traceback)

    for _ in range(2):
        fail()
    gc.collect()
    assert not unraisable, [str(u.exc_value) for u in unraisable]
