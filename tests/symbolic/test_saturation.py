"""Node-local saturation: the native kernel against the pure-Python reference, both against chaining."""
from __future__ import annotations

import os
import random

import pytest

from symsup.errors import BudgetExceeded
from symsup.examples.towers import cat_mouse_tower
from symsup.symbolic import setup, saturation, synthesize
from symsup.symbolic.fixpoints import Budget, Explorer
from symsup.symbolic.saturation import Saturation

from symbolic_helpers import random_problem


@pytest.fixture
def native():
    if saturation.NATIVE is None:
        if os.environ.get("SYMSUP_CI") == "1":
            pytest.fail("the native saturation kernel is not built (scripts/setup.sh builds it)")
        pytest.skip("the native saturation kernel is not built (run scripts/setup.sh)")
    return saturation.NATIVE


def _random_subset(b, enc, rng, n):
    """A union of n random states (cubes over the current bits)."""
    u = b.false
    names = list(enc.current_vars)
    for _ in range(n):
        cube = b.true
        for v in names:
            if rng.random() < 0.7:
                cube = cube & (b.var(v) if rng.random() < 0.5 else ~b.var(v))
        u = u | cube
    return u & enc.valid()


@pytest.mark.parametrize("seed", range(60))
def test_native_equals_python_equals_chaining(native, seed):
    """Forward and backward, with and without a random constraint W: the same BDD node from all three."""
    rng = random.Random(seed)
    model = random_problem(seed).efa
    enc, rels, _ = setup(model, "cudd", "force", False, None, None, None)
    b = rels.b
    start = _random_subset(b, enc, rng, rng.randint(1, 4)) | rels.initial
    within = None if seed % 2 else _random_subset(b, enc, rng, rng.randint(3, 30)) | start
    chaining = Explorer(b, "chaining", Budget(b, None, None, None))
    for forward in (True, False):
        clusters = [c for c in rels.clusters if forward or rng.random() < 0.8]
        results = [Saturation(b, clusters, forward, lambda fires: None, native=n).fixpoint(start, within)
                   for n in (True, False)]
        ref = (chaining.forward if forward else chaining.backward)(start, within, clusters, "test")
        assert results[0] == results[1] == ref


@pytest.mark.parametrize("seed", range(30))
def test_native_step_equals_preimage(native, seed):
    """W ∧ Pre_T(Z) in one walk equals CUDD's rename-and-product, for every event relation."""
    rng = random.Random(seed)
    model = random_problem(100 + seed).efa
    enc, rels, _ = setup(model, "cudd", "force", False, None, None, None)
    b = rels.b
    z = _random_subset(b, enc, rng, rng.randint(1, 20))
    w = _random_subset(b, enc, rng, rng.randint(1, 20)) | z
    steps = Saturation(b, [], forward=False, tick=lambda fires: None, native=True)
    for r in rels.events.values():
        assert steps.step(r.rel, r.qnext, z, w) == b.preimage(r.rel, z, r.qnext, r.to_next) & w


def test_native_budget_and_progress(native):
    """The time limit and the progress reporter reach into the kernel: a clean BudgetExceeded mid-fixpoint."""
    lines: list[str] = []
    with pytest.raises(BudgetExceeded, match="time limit"):
        synthesize(cat_mouse_tower(3, 2), time_limit=0.3, progress=lines.append)


@pytest.mark.parametrize("backend", ("cudd", "autoref"))
def test_after_sifting(backend):
    """After sifting, saturation reads the new levels; on CUDD the current/next pairs stay grouped (so it
    saturates), on autoref they may come apart (then the fixpoint falls back to chaining): same sets."""
    problem = cat_mouse_tower(2, 1)
    enc, rels, _ = setup(problem.efa, backend, "model", False, None, None, None)
    b = rels.b
    b.keep_adjacent(zip(enc.current_vars, enc.next_vars))  # what synthesize(reorder=True) does
    before = [b.level(v) for v in enc.variables]
    b.reorder()
    assert [b.level(v) for v in enc.variables] != before  # the model order is not sifting's fixed point
    sat = Saturation(b, rels.clusters, True, lambda fires: None)
    if backend == "cudd":
        assert sat.adjacent
    explorer = Explorer(b, "saturation", Budget(b, None, None, None))
    chaining = Explorer(b, "chaining", Budget(b, None, None, None))
    assert explorer.forward(rels.initial, None, rels.clusters, "t") == chaining.forward(
        rels.initial, None, rels.clusters, "t")
    bad = rels.bad
    assert explorer.backward(bad, None, rels.clusters, "t") == chaining.backward(bad, None, rels.clusters, "t")


@pytest.mark.parametrize("in_kernel", (True, False))
def test_explorer_accounts_every_firing(native, in_kernel, monkeypatch):
    """Each cluster firing is one image and one iteration of its phase, whether the kernel reports every 1,024th
    firing or the Python reference every one: the budget's image count, the phase's iteration count (summed over
    the phase's calls) and the iteration each budget check names agree with the firings of a bare Saturation."""
    monkeypatch.setenv("SYMSUP_NATIVE", "1" if in_kernel else "0")
    enc, rels, _ = setup(cat_mouse_tower(2, 1).efa, "cudd", "force", False, None, None, None)
    b = rels.b
    fires = []
    for forward, start in ((True, rels.initial), (False, rels.bad)):
        bare = Saturation(b, rels.clusters, forward, lambda fires: None, native=in_kernel)
        bare.fixpoint(start, None)
        fires.append(bare.fires)
    assert fires[0] > 1024  # the kernel reports to the budget at least once

    budget = Budget(b, None, None, None)
    checks: list[tuple[str, int, int]] = []

    def tick(phase: str, iteration: int, images: int = 1, **kw) -> None:
        checks.append((phase, iteration, images))
        Budget.tick(budget, phase, iteration, images=images, **kw)
    budget.tick = tick
    explorer = Explorer(b, "saturation", budget)
    explorer.forward(rels.initial, None, rels.clusters, "reach")
    assert budget.images == explorer.iterations["reach"] == fires[0]
    explorer.backward(rels.bad, None, rels.clusters, "reach")  # a second call of the same phase continues it
    assert budget.images == explorer.iterations["reach"] == fires[0] + fires[1]
    assert checks and {phase for phase, _, _ in checks} == {"reach"}
    iterations = [it for _, it, _ in checks]
    assert iterations == sorted(set(iterations)) and 0 < iterations[0] and iterations[-1] <= sum(fires)
    assert sum(images for _, _, images in checks) <= budget.images
