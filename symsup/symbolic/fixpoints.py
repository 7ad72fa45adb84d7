"""The supC fixpoints over the partitioned relation, with chaining or saturation-style exploration.

With T = ∨_σ T_σ, Tu = ∨_{σ ∈ Σu} T_σ, Pre_T(Z) = ∃x'. T(x, x') ∧ Z(x') and Img_T(Z) = (∃x. Z ∧ T)[x' → x]:

* controllability: Bad = μZ. (S ∧ ¬C) ∨ (S ∧ Pre_Tu(Z)), then C ← C ∧ ¬Bad (S: the search space);
* nonblocking:     N = μZ. (C ∧ Qm) ∨ (C ∧ Pre_T(Z)), then C ← N;
* reachability:    R = μZ. (C ∧ {x0}) ∨ (C ∧ Img_T(Z)).

supC is the greatest fixpoint of the first two, started from C0 = S ∧ ¬Bad0 with Bad0 = ∨_{σ ∈ Σu} PE_σ ∧ ¬SE_σ
(a plant-enabled uncontrollable event that a specification disables); the supervisor's states are R.
``fixpoint_order`` names the phases, e.g. ``ctrl-nb-reach``; a leading ``reach`` first restricts the search
space S to the reachable states of G ‖ E (S is the set of valid codes otherwise).

Each least fixpoint runs with one of two strategies.  ``saturation`` (the default) is node-local constrained
saturation (:mod:`.saturation`): the fixpoint is built bottom-up in the BDD, each cluster fired at its top
level on nodes whose cofactors are already saturated.  ``chaining`` applies the clusters in passes, each to
the states added since the previous pass, re-applying a cluster only when one sharing a component with it
has grown Z; it is kept for comparison.
"""
from __future__ import annotations

import time
from collections.abc import Callable

from symsup.errors import BudgetExceeded
from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.relations import Cluster
from symsup.symbolic.saturation import Saturation

STRATEGIES = ("chaining", "saturation")
DEFAULT_STRATEGY = "saturation"
DEFAULT_FIXPOINT_ORDER = "reach-ctrl-nb-reach"
FIXPOINT_ORDERS = ("ctrl-nb-reach", "nb-ctrl-reach", "reach-ctrl-nb-reach", "reach-nb-ctrl-reach",
                   "ctrl-nb", "nb-ctrl")


class Budget:
    """Node and time limits checked between images (and between the steps of building the relations); also the
    progress reporter and the statistics.  The time counts from ``start`` (a ``time.perf_counter()`` reading,
    default now)."""

    CHECK_EVERY = 0.05  # seconds between (table-scanning) node counts
    REPORT_EVERY = 1.0

    def __init__(self, b: Backend, max_nodes: int | None, time_limit: float | None,
                 progress: Callable[[str], None] | None, start: float | None = None) -> None:
        self.b, self.max_nodes, self.time_limit, self.progress = b, max_nodes, time_limit, progress
        self.start = time.perf_counter() if start is None else start
        self._next_check = self.start
        self._next_report = self.start + self.REPORT_EVERY
        self.images = 0
        self.peak = 0

    def tick(self, phase: str, iteration: int, force: bool = False, image: bool = True, images: int = 1) -> None:
        """Account ``images`` images (none if ``image`` is False); raise :class:`BudgetExceeded` past a limit."""
        self.images += images if image else 0
        now = time.perf_counter()
        if self.time_limit is not None and now - self.start > self.time_limit:
            raise BudgetExceeded(f"time limit of {self.time_limit:g} s exceeded during {phase} "
                                 f"(iteration {iteration}, {self.images} images)")
        if not force and now < self._next_check:
            return
        live = self.b.live_nodes()
        # CUDD's node count scans its tables (ms on large managers): keep it to about 2% of the run time
        self._next_check = now + max(self.CHECK_EVERY, 50 * (time.perf_counter() - now))
        self.peak = max(self.peak, live)
        if self.max_nodes is not None and live > self.max_nodes:
            raise BudgetExceeded(f"node limit of {self.max_nodes} live BDD nodes exceeded during {phase} "
                                 f"({live} live nodes, iteration {iteration})")
        if self.progress is not None and now >= self._next_report:
            self._next_report = now + self.REPORT_EVERY
            self.progress(f"symbolic: {phase}: iteration {iteration}, {live} live nodes, "
                          f"{self.images} images, {now - self.start:.1f} s")


class Explorer:
    """Least fixpoints μZ. A ∨ (W ∧ step(Z)) over a list of clusters."""

    def __init__(self, b: Backend, strategy: str, budget: Budget) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r} (choose from {', '.join(STRATEGIES)})")
        self.b, self.strategy, self.budget = b, strategy, budget
        self.iterations: dict[str, int] = {}

    def forward(self, init: Node, within: Node | None, clusters: list[Cluster], phase: str) -> Node:
        b = self.b
        z = self._saturate(init, within, clusters, phase, forward=True) if self.strategy == "saturation" else None
        if z is not None:
            return z
        return self._chain(init if within is None else init & within, within, clusters, phase,
                           lambda c, z: b.image(c.rel, z, c.qcur, c.to_cur))

    def backward(self, target: Node, within: Node | None, clusters: list[Cluster], phase: str) -> Node:
        b = self.b
        z = self._saturate(target, within, clusters, phase, forward=False) if self.strategy == "saturation" else None
        if z is not None:
            return z
        return self._chain(target, within, clusters, phase,
                           lambda c, z: b.preimage(c.rel, z, c.qnext, c.to_next))

    def _saturate(self, z: Node, within: Node | None, clusters: list[Cluster], phase: str,
                  forward: bool) -> Node | None:
        """Node-local saturation (:mod:`.saturation`), iterations counting the cluster firings; None where
        dynamic reordering (without groups) separated a bit from its next copy: then the caller chains."""
        n = self.iterations.get(phase, 0)
        budget = self.budget
        counted = [0]  # firings already accounted as images (the kernel reports every 1,024th)

        def tick(fires: int) -> None:
            budget.tick(phase, n + fires, images=fires - counted[0])
            counted[0] = fires
        sat = Saturation(self.b, clusters, forward, tick)
        if not sat.adjacent:
            return None
        z = sat.fixpoint(z, within)
        budget.images += sat.fires - counted[0]
        self.iterations[phase] = n + sat.fires
        return z

    def _chain(self, z: Node, within: Node | None, clusters: list[Cluster], phase: str,
               step: Callable[[Cluster, Node], Node]) -> Node:
        """Chaining: passes over the clusters in a fixed order, each image of the states added since the
        previous pass began unioned in at once; a cluster is re-applied only when a cluster sharing a
        component with it has changed Z.  Without a constraint W that is exact (events on disjoint
        components commute); under W it is not (W may admit a state along one interleaving only), so passes
        are repeated from all clusters until one adds nothing."""
        b = self.b
        deps = _dependencies(clusters)
        n = len(clusters)
        rounds = self.iterations.get(phase, 0)
        while True:
            dirty = [True] * n
            todo = list(range(n))
            prev, grew = z, False  # states added during the previous pass: the only ones whose successors may be new
            while todo:
                rounds += 1
                added = b.false
                for i in todo:
                    dirty[i] = False
                    new = step(clusters[i], prev | added)
                    if within is not None:
                        new = new & within
                    self.budget.tick(phase, rounds)
                    new = new & ~z
                    if new != b.false:
                        z, added, grew = z | new, added | new, True
                        for j in deps[i]:
                            dirty[j] = True
                todo = [i for i in range(n) if dirty[i]]
                prev = added
            if within is None or not grew:
                break
        self.iterations[phase] = rounds
        return z


def _dependencies(clusters: list[Cluster]) -> list[list[int]]:
    """For each cluster, the clusters sharing at least one component with it (itself included)."""
    by_comp: dict[int, list[int]] = {}
    for k, c in enumerate(clusters):
        for i in c.comps:
            by_comp.setdefault(i, []).append(k)
    out = []
    for c in clusters:
        seen: set[int] = set()
        for i in c.comps:
            seen.update(by_comp[i])
        out.append(sorted(seen))
    return out


def parse_order(fixpoint_order: str) -> tuple[bool, tuple[str, ...], bool]:
    """(reach first, the ctrl/nb phases in loop order, reach last) of e.g. ``reach-ctrl-nb-reach``."""
    if fixpoint_order not in FIXPOINT_ORDERS:
        raise ValueError(f"unknown fixpoint order {fixpoint_order!r} (choose from {', '.join(FIXPOINT_ORDERS)})")
    parts = fixpoint_order.split("-")
    first = parts[0] == "reach"
    last = parts[-1] == "reach"
    loop = tuple(p for p in parts if p != "reach")
    return first, loop, last


def supc(b: Backend, explorer: Explorer, clusters: list[Cluster], valid: Node, initial: Node, marked: Node,
         bad: Node, fixpoint_order: str, phase_seconds: dict[str, float]) -> tuple[Node, Node, Node, int]:
    """(R, C, S, outer iterations): the supervisor's states R ⊆ C, C the supC fixpoint (R = C without
    reach), S the search space (reachable states of G ‖ E with a leading reach, else all valid codes)."""
    first, loop, last = parse_order(fixpoint_order)
    unc = [c for c in clusters if not c.controllable]
    t = time.perf_counter()
    space = valid
    if first:
        space = explorer.forward(initial, None, clusters, "reach(G||E)")
    phase_seconds["reach_plant"] = time.perf_counter() - t
    c = space & ~bad
    rounds = 0
    t_ctrl = t_nb = 0.0
    while True:
        rounds += 1
        old = c
        for phase in loop:
            t = time.perf_counter()
            if phase == "ctrl":
                if unc:
                    c = c & ~explorer.backward(space & ~c, space if first else None, unc, "controllability")
                t_ctrl += time.perf_counter() - t
            else:
                c = explorer.backward(c & marked, c, clusters, "nonblocking")
                t_nb += time.perf_counter() - t
            explorer.budget.tick(phase, rounds, force=True, image=False)
        if c == old or c == b.false:
            break
    phase_seconds["controllability"] = t_ctrl
    phase_seconds["nonblocking"] = t_nb
    t = time.perf_counter()
    if (initial & c) == b.false:
        r = b.false
    elif last:
        r = explorer.forward(initial, c, clusters, "reach(S)")
    else:
        r = c
    phase_seconds["reach"] = time.perf_counter() - t
    return r, c, space, rounds
