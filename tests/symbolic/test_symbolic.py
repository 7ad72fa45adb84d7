"""The symbolic supC engine against textbook oracles and the explicit engine."""
from __future__ import annotations

import itertools

import pytest

import symsup
import symsup.explicit as explicit
from symsup.cif import load as load_cif
from symsup.errors import BudgetExceeded, SymsupError
from symsup.examples.random_models import random_problem as shared_random_problem, varied_parameters
from symsup.examples.textbook import small_factory, small_factory_chain
from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem
from symsup.symbolic import FIXPOINT_ORDERS, ORDERS, STRATEGIES, fixpoints, synthesize

from symbolic_helpers import closed_loop, random_problem, tuples

BACKENDS = ("cudd", "autoref")
CONFIGS = list(itertools.product(ORDERS, STRATEGIES, FIXPOINT_ORDERS[:4]))


def _check_against_explicit(problem, **kw):
    sup = synthesize(problem, **kw)
    ref = explicit.synthesize(problem)
    assert (sup.controlled_states, sup.controlled_transitions) == (ref.controlled_states, ref.controlled_transitions)
    assert sup.empty == ref.empty
    assert explicit.equivalent(sup.to_automaton(), ref.to_automaton())
    return sup


@pytest.mark.parametrize("seed", range(120))
def test_random_cudd(seed):
    order, strategy, fixpoint_order = CONFIGS[seed % len(CONFIGS)]
    _check_against_explicit(random_problem(seed), order=order, strategy=strategy, fixpoint_order=fixpoint_order)


@pytest.mark.parametrize("seed", range(30))
def test_random_autoref(seed):
    order, strategy, fixpoint_order = CONFIGS[(7 * seed) % len(CONFIGS)]
    _check_against_explicit(random_problem(1000 + seed), backend="autoref", order=order, strategy=strategy,
                            fixpoint_order=fixpoint_order)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2000, 2600))
def test_random_many(seed):
    order, strategy, fixpoint_order = CONFIGS[seed % len(CONFIGS)]
    for backend in BACKENDS:
        _check_against_explicit(random_problem(seed), backend=backend, order=order, strategy=strategy,
                                fixpoint_order=fixpoint_order)


def shared_case(seed):
    """The libFAUDES differential's cases (same generator, same parameter sweep)."""
    return shared_random_problem(seed, **varied_parameters(seed))


def test_random_cases_are_mostly_nonempty():
    """The random problems these tests run on are mostly non-trivial (an empty supC checks little)."""
    for cases in ([random_problem(s) for s in range(120)], [random_problem(3000 + s) for s in range(25)],
                  [shared_case(s) for s in range(200)]):
        empty = sum(explicit.synthesize(p).empty for p in cases)
        assert empty <= 0.2 * len(cases), f"{empty} of {len(cases)} random cases have an empty supervisor"


@pytest.mark.parametrize("block", range(4))
def test_shared_generator(block):
    for seed in range(block * 50, block * 50 + 50):
        order, strategy, fixpoint_order = CONFIGS[seed % len(CONFIGS)]
        backend = BACKENDS[seed % 5 == 0]
        _check_against_explicit(shared_case(seed), backend=backend, order=order, strategy=strategy,
                                fixpoint_order=fixpoint_order)


@pytest.mark.slow
@pytest.mark.parametrize("block", range(4, 20))
def test_shared_generator_many(block):
    for seed in range(block * 50, block * 50 + 50):
        order, strategy, fixpoint_order = CONFIGS[seed % len(CONFIGS)]
        for backend in BACKENDS:
            _check_against_explicit(shared_case(seed), backend=backend, order=order, strategy=strategy,
                                    fixpoint_order=fixpoint_order)


def test_clustered_order_and_plant_states():
    from symsup.examples.large import factory_network
    from symsup.symbolic import plant_states
    from symsup.symbolic.ordering import variable_order
    p = factory_network(2, 3)
    order = variable_order(p.efa, "clustered")
    assert sorted(order) == list(range(len(p.components)))
    assert synthesize(p, order="clustered").controlled_states == explicit.synthesize(p).controlled_states
    for q in (p, small_factory_chain(3, 2), random_problem(7)):
        assert plant_states(q) == explicit.plant_states(q)
        assert plant_states(q, backend="autoref", strategy="chaining") == explicit.plant_states(q)


@pytest.mark.parametrize("seed", range(6))
def test_counts_independent_of_configuration(seed):
    problem = random_problem(500 + seed) if seed else small_factory_chain(3, 2)
    counts = {(synthesize(problem, order=o, strategy=s, fixpoint_order=f).controlled_states,
               synthesize(problem, order=o, strategy=s, fixpoint_order=f).controlled_transitions)
              for o, s, f in CONFIGS}
    counts.add((synthesize(problem, reorder=True).controlled_states,
                synthesize(problem, reorder=True).controlled_transitions))
    assert len(counts) == 1


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("seed", range(25))
def test_guards_rederive_controlled_behaviour(backend, seed):
    problem = random_problem(3000 + seed) if seed else small_factory_chain(3, 1)
    sup = synthesize(problem, backend=backend)
    if sup.empty:  # counted in test_random_cases_are_mostly_nonempty; no initial state survives
        assert sup.controlled_states == 0 and not sup.contains(tuple(a.initial for a in problem.components))
        return
    reached, transitions, nonblocking = closed_loop(sup)
    assert reached == tuples(sup)
    assert transitions == sup.controlled_transitions
    assert nonblocking


def test_guards_are_simplified_and_exported():
    sup = synthesize(small_factory_chain(4, 2))
    assert set(sup.guards) == {e.name for e in sup.problem.events if e.controllable}
    psi = sup.psi_functions()
    assert len(psi) == len(sup.problem.events)
    assert all(f == sup.backend.true for f, e in zip(psi, sup.problem.events) if not e.controllable)
    b = sup.backend
    for name, g in sup.guards.items():
        r = sup.relations.events[name]
        unsimplified = b.preimage(r.rel, sup.controlled, r.qnext, r.to_next) & sup.controlled
        care = sup.controlled & r.plant_enabled
        assert (g & care) == (unsimplified & care)
        assert b.dag_size(g) <= b.dag_size(unsimplified)
    support = {v for bits in sup.state_bits for v in bits}
    assert all(b.bdd.support(g) <= support for g in sup.guards.values())


def test_no_reach_order_keeps_unreachable_states():
    p = Problem([Automaton.build("G", {"a": True, "b": False}, [("0", "a", "1"), ("2", "b", "1")], "0", ["1"],
                                 states=["0", "1", "2", "3"])])
    full = synthesize(p, fixpoint_order="ctrl-nb")
    exact = synthesize(p)
    assert not full.reachable and exact.reachable
    assert (exact.controlled_states, full.controlled_states) == (2, 3)


def test_no_reach_order_is_empty_without_the_initial_state():
    """Without a final reach supC keeps states it does not reach, but a supC without the initial state is still
    empty: u (uncontrollable) leads from the initial 0 to the blocking 2, while 1 (marked, a loop) stays."""
    p = Problem([Automaton.build("G", {"a": True, "u": False}, [("0", "u", "2"), ("1", "a", "1")], "0", ["1"],
                                 states=["0", "1", "2"])])
    for order in ("ctrl-nb", "nb-ctrl"):
        sup = synthesize(p, fixpoint_order=order)
        assert sup.empty and sup.controlled_states == 0


SEVERAL_INITIAL = """
controllable c;
uncontrollable u;
plant automaton p:
  disc int[0..3] x in any;
  location l: initial; marked;
    edge c when x < 2 do x := x + 1;
    edge u when x = 2 do x := 3;
    edge u when x = 3;
end
requirement invariant p.x != 3;
"""


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_initial_states_outside_supc_are_not_reached(tmp_path, strategy):
    """x starts anywhere in 0..3; x = 3 is bad and u (uncontrollable) leads there from 2, so supC is {0, 1} (c
    disabled at 1): the initial states 2 and 3 lie outside it, and the final reach starts from those inside."""
    path = tmp_path / "several_initial.cif"
    path.write_text(SEVERAL_INITIAL)
    sup = symsup.synthesize(load_cif(path), strategy=strategy)
    assert (sup.controlled_states, sup.controlled_transitions) == (2, 1)


def test_empty_supervisor():
    g = Automaton.build("G", {"a": True, "u": False}, [("0", "a", "1"), ("0", "u", "2")], "0", ["1"])
    e = Automaton.build("E", {"u": False}, [], "0", ["0"])
    sup = synthesize(Problem([g], [e]))
    assert sup.empty and sup.controlled_transitions == 0
    assert sup.to_automaton().num_states == 1 and not sup.to_automaton().marked


def test_exact_count_beyond_double_precision():
    n = 40  # 3^40 > 2^53: the count must come from exact integer arithmetic
    plants = [Automaton.build(f"G{i}", {f"a{i}": True, f"b{i}": True},
                              [("0", f"a{i}", "1"), ("1", f"b{i}", "2"), ("2", f"a{i}", "0")], "0", ["0", "1", "2"])
              for i in range(n)]
    sup = synthesize(Problem(plants))
    assert sup.controlled_states == 3 ** n
    assert sup.controlled_transitions == n * 3 ** n  # every machine state has one outgoing event
    with pytest.raises(SymsupError, match="more than"):
        sup.to_automaton()


def test_state_names_and_initial_first():
    sup = synthesize(small_factory())
    a = sup.to_automaton()
    assert a.states[0] == "I.I.0.0"
    assert a.event_names == tuple(e.name for e in sup.problem.events)
    assert sup.contains((0, 0, 0, 0))


@pytest.mark.parametrize("backend", BACKENDS)
def test_budgets(backend):
    with pytest.raises(BudgetExceeded, match="node limit"):
        synthesize(small_factory_chain(4, 2), backend=backend, max_nodes=10)
    with pytest.raises(BudgetExceeded, match="time limit"):
        synthesize(small_factory_chain(4, 2), backend=backend, time_limit=0.0)


def test_progress(monkeypatch):
    from symsup.symbolic import fixpoints
    monkeypatch.setattr(fixpoints.Budget, "REPORT_EVERY", 0.0)
    monkeypatch.setattr(fixpoints.Budget, "CHECK_EVERY", 0.0)
    lines: list[str] = []
    synthesize(small_factory_chain(3, 1), progress=lines.append)
    assert lines and all("live nodes" in m and "iteration" in m for m in lines)


def test_bad_options():
    p = small_factory()
    for kw in ({"backend": "nope"}, {"order": "nope"}, {"strategy": "nope"}, {"fixpoint_order": "nope"}):
        with pytest.raises((SymsupError, ValueError)):
            synthesize(p, **kw)


@pytest.mark.parametrize("seed", range(8))
def test_single_guard_equals_the_full_derivation(seed):
    """guard(σ) before the guards were all derived computes σ's alone, and it is the node the full derivation
    gives; asking for one does not derive the others (no "guards" phase yet)."""
    problem = random_problem(300 + seed)
    first = synthesize(problem)
    events = [n for n, c in first.model.events if c]
    single = {n: first.guard(n) for n in events}
    assert "guards" not in first.stats["phase_seconds"]
    assert single == first.guards and "guards" in first.stats["phase_seconds"]
    with pytest.raises(SymsupError, match="not a controllable event"):
        first.guard("no such event")


def test_chaining_counts_its_passes():
    """G: 0 -a-> 1, 1 marked, one cluster. Forward reach: pass 1 adds {1}, pass 2 adds nothing (2). Backward
    within C = {0, 1}: pass 1 adds {0}, pass 2 nothing, then (under a constraint) one more pass from all of Z
    to confirm (3); reach(S) likewise (3); one supC round."""
    p = Problem([Automaton.build("G", {"a": True}, [("0", "a", "1")], "0", ["1"])])
    sup = synthesize(p, strategy="chaining")
    assert sup.stats["iterations"] == {"supc": 1, "reach(G||E)": 2, "nonblocking": 3, "reach(S)": 3}


def _ladder() -> Problem:
    """A ladder whose uncontrollable steps cut off one rung per supC round (several rounds)."""
    return Problem([Automaton.build("L", {"go": True, "to": True, "back": True, "u": False},
                                    [("0", "go", "y2"), ("y2", "to", "x2"), ("x2", "u", "y1"), ("x2", "back", "0"),
                                     ("y1", "to", "x1"), ("x1", "u", "d"), ("x1", "back", "0")], "0", ["0"])])


def _fake_clock(monkeypatch, start: float) -> list[float]:
    """fixpoints' clock replaced by ``clock[0]``, which only the test moves."""
    clock = [start]
    monkeypatch.setattr(fixpoints, "time", type("Clock", (), {"perf_counter": staticmethod(lambda: clock[0])}))
    return clock


def test_chaining_counts_accumulate_over_rounds_and_the_budget_is_told_the_pass(monkeypatch):
    """Each nonblocking fixpoint takes at least two passes (one that adds, one that confirms), and the count
    is over all supC rounds; the budget (time, nodes, progress) is told the phase and the pass number."""
    ladder = _ladder()
    sup = synthesize(ladder, strategy="chaining")
    rounds = sup.stats["iterations"]["supc"]
    assert rounds >= 3 and sup.stats["iterations"]["nonblocking"] >= 2 * rounds
    ticks: list[tuple[str, int]] = []
    tick = fixpoints.Budget.tick
    monkeypatch.setattr(fixpoints.Budget, "tick", lambda self, phase, it, *a, **k: (
        ticks.append((phase, it)), tick(self, phase, it, *a, **k))[1])
    synthesize(Problem([Automaton.build("G", {"a": True}, [("0", "a", "1")], "0", ["1"])]), strategy="chaining")
    assert [t for t in ticks if t[0] == "reach(G||E)"] == [("reach(G||E)", 1), ("reach(G||E)", 2)]
    assert [it for ph, it in ticks if ph == "nonblocking"] == [1, 2, 3]

def test_guard_of_an_event_never_plant_enabled_in_x_is_false():
    """With no state of X where the plant enables σ (here: σ leaves only an unreachable state), g_σ is FALSE,
    not a restriction to an empty care set (which is any function); both engines agree."""
    g = Automaton("G", (Event("a", True), Event("c", True)), ("s0", "s1", "s2"), 0, frozenset({0, 1}),
                  ((0, 0, 1), (2, 1, 0)))
    sup = synthesize(Problem([g]))
    assert sup.guard("c") == sup.backend.false and sup.guard("a") != sup.backend.false
    c = sup.problem.event_index["c"]
    assert sup.guard_cubes(c) == [] == explicit.synthesize(Problem([g])).guard_cubes(c)


@pytest.mark.parametrize("fixpoint_order", FIXPOINT_ORDERS)
@pytest.mark.parametrize("strategy", STRATEGIES)
def test_supc_bookkeeping(monkeypatch, fixpoint_order, strategy):
    """supC's phases in the order asked for, and its statistics with a clock that moves only inside the
    fixpoints (phase p's calls take cost[p] s each): each phase's seconds are the sum of its calls; every loop
    phase ends in a forced budget check (node limit and progress) that names the phase and the supC round,
    rounds 1..R with R the reported count; and the image count is the images of the fixpoints, none added by
    those checks (under saturation each firing is one image and one iteration; a chaining pass applies at least
    one cluster)."""
    ladder = _ladder()
    now = _fake_clock(monkeypatch, 1e6)
    cost = {"reach(G||E)": 1.0, "controllability": 10.0, "nonblocking": 100.0, "reach(S)": 1000.0}
    calls: list[str] = []
    forced: list[tuple[str, int]] = []
    for name in ("forward", "backward"):
        run = getattr(fixpoints.Explorer, name)

        def timed(self, start, within, clusters, phase, run=run):
            calls.append(phase)
            now[0] += cost[phase]
            return run(self, start, within, clusters, phase)
        monkeypatch.setattr(fixpoints.Explorer, name, timed)
    tick = fixpoints.Budget.tick

    def record(self, phase, iteration, force=False, image=True, images=1):
        if force:
            forced.append((phase, iteration))
        tick(self, phase, iteration, force=force, image=image, images=images)
    monkeypatch.setattr(fixpoints.Budget, "tick", record)

    sup = synthesize(ladder, strategy=strategy, fixpoint_order=fixpoint_order)
    first, loop, last = fixpoints.parse_order(fixpoint_order)
    seconds, iterations = sup.stats["phase_seconds"], sup.stats["iterations"]
    for key, phase in (("reach_plant", "reach(G||E)"), ("controllability", "controllability"),
                       ("nonblocking", "nonblocking"), ("reach", "reach(S)")):
        assert seconds[key] == cost[phase] * calls.count(phase), key
    assert calls.count("reach(G||E)") == first and calls.count("reach(S)") == last
    rounds = iterations["supc"]
    assert rounds >= 2
    names = {"ctrl": "controllability", "nb": "nonblocking"}
    assert [c for c in calls if c in names.values()] == [names[p] for _ in range(rounds) for p in loop]
    assert forced == [("encoding", 0)] + [(p, r) for r in range(1, rounds + 1) for p in loop]
    fixpoint_iterations = sum(n for phase, n in iterations.items() if phase != "supc")
    if strategy == "saturation":
        assert sup.stats["images"] == fixpoint_iterations
    else:
        assert sup.stats["images"] >= fixpoint_iterations


class _Manager:
    """A backend whose live-node count is set by the test and whose counting takes ``cost`` seconds of ``clock``."""

    def __init__(self, clock: list[float], cost: float = 0.0) -> None:
        self.clock, self.cost, self.live, self.counts = clock, cost, 0, 0

    def live_nodes(self) -> int:
        self.counts += 1
        self.clock[0] += self.cost
        return self.live


def _budget(monkeypatch, max_nodes=None, time_limit=None, cost=0.0):
    clock = _fake_clock(monkeypatch, 100.0)
    lines: list[str] = []
    m = _Manager(clock, cost)
    return fixpoints.Budget(m, max_nodes, time_limit, lines.append), m, clock, lines


def test_budget_counts_images_and_reports_progress(monkeypatch):
    """Images: one per tick, ``images`` of them, none with image=False. Progress: a line at most every
    REPORT_EVERY s (the first one REPORT_EVERY s after the start), naming phase, iteration, live nodes, images
    and the elapsed time; the peak is the largest count seen."""
    budget, m, clock, lines = _budget(monkeypatch)
    m.live = 7
    budget.tick("reach", 1)
    budget.tick("reach", 2, images=3)
    budget.tick("ctrl", 1, force=True, image=False)
    assert budget.images == 4 and lines == [] and budget.peak == 7
    clock[0] += fixpoints.Budget.REPORT_EVERY
    m.live = 5
    budget.tick("reach", 3)
    assert lines == ["symbolic: reach: iteration 3, 5 live nodes, 5 images, 1.0 s"] and budget.peak == 7
    clock[0] += fixpoints.Budget.REPORT_EVERY / 2
    budget.tick("reach", 4, force=True)
    assert len(lines) == 1  # a forced check counts nodes but reports only on the reporting schedule
    clock[0] += fixpoints.Budget.REPORT_EVERY / 2
    m.live = 9
    budget.tick("nb", 2, force=True)
    assert lines[1] == "symbolic: nb: iteration 2, 9 live nodes, 7 images, 2.0 s" and budget.peak == 9


def test_budget_counts_nodes_on_a_schedule(monkeypatch):
    """Live nodes are counted at the first tick, then not before CHECK_EVERY s have passed, or 50 times the
    last count's duration where counting is slow; a forced tick always counts."""
    every = fixpoints.Budget.CHECK_EVERY
    budget, m, clock, _ = _budget(monkeypatch)
    budget.tick("reach", 1)
    budget.tick("reach", 2)
    assert m.counts == 1 and budget.peak == 0
    clock[0] += every * 0.9
    budget.tick("reach", 3)
    assert m.counts == 1
    budget.tick("reach", 4, force=True)
    assert m.counts == 2
    clock[0] += every
    budget.tick("reach", 5)
    assert m.counts == 3
    slow, m2, clock2, _ = _budget(monkeypatch, cost=0.1)  # a count of 0.1 s at 100: the next one at 105
    slow.tick("reach", 1)
    clock2[0] = 104.95
    slow.tick("reach", 2)
    assert m2.counts == 1
    clock2[0] = 105.05
    slow.tick("reach", 3)
    assert m2.counts == 2


def test_budget_limits_name_phase_iteration_and_size(monkeypatch):
    budget, m, clock, _ = _budget(monkeypatch, max_nodes=10, time_limit=5.0)
    m.live = 10
    budget.tick("reach", 1)  # at the limits: no error
    clock[0] += 5.0
    budget.tick("reach", 2, force=True)
    m.live = 11
    with pytest.raises(BudgetExceeded) as nodes:
        budget.tick("nonblocking", 3, force=True)
    assert str(nodes.value) == ("node limit of 10 live BDD nodes exceeded during nonblocking "
                                "(11 live nodes, iteration 3)")
    m.live = 0
    clock[0] += 0.5
    with pytest.raises(BudgetExceeded) as late:
        budget.tick("controllability", 4, images=2)
    assert str(late.value) == "time limit of 5 s exceeded during controllability (iteration 4, 5 images)"


def test_unknown_fixpoint_order_and_strategy_name_the_choices():
    orders = "ctrl-nb-reach, nb-ctrl-reach, reach-ctrl-nb-reach, reach-nb-ctrl-reach, ctrl-nb, nb-ctrl"
    with pytest.raises(ValueError, match=rf"^unknown fixpoint order 'nope' \(choose from {orders}\)$"):
        fixpoints.parse_order("nope")
    with pytest.raises(ValueError, match=r"^unknown strategy 'nope' \(choose from chaining, saturation\)$"):
        fixpoints.Explorer(None, "nope", None)
    assert fixpoints.parse_order("reach-nb-ctrl-reach") == (True, ("nb", "ctrl"), True)
    assert fixpoints.parse_order("ctrl-nb") == (False, ("ctrl", "nb"), False)
