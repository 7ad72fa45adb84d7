"""Reference evaluations of Ψ and of the controlled behaviour that do not go through jaxsim.des."""
from __future__ import annotations

import types

import jax
import numpy as np
import pytest

from jaxsim.des import runtime, tables
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor


def state_sizes(problem: Problem) -> np.ndarray:
    """|Q_c| per component of a problem."""
    return np.array([a.num_states for a in problem.components], dtype=np.int64)


def all_states(sizes: np.ndarray) -> np.ndarray:
    """Every product state, int[Π|Q_c|, C]."""
    return np.indices(tuple(int(n) for n in sizes)).reshape(len(sizes), -1).T.astype(np.int64)


def random_states(sizes: np.ndarray, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.stack([rng.integers(0, int(s), n) for s in sizes], axis=1)


def state_codes(sizes: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Mixed-radix codes in Python integers' range (int64 suffices for the models here)."""
    assert float(np.prod(sizes.astype(float))) < 2.0 ** 62
    code = np.zeros(q.shape[0], dtype=np.int64)
    for c, s in enumerate(sizes.tolist()):
        code = code * int(s) + q[:, c]
    return code


def row_index(sup: Supervisor):
    """q ↦ its row in ``sup.state_tuples()`` (−1 off X), for a problem's supervisor (q = the state tuple)."""
    sizes = state_sizes(sup.problem)
    codes = state_codes(sizes, sup.state_tuples())
    order = np.argsort(codes)

    def index(q: np.ndarray) -> np.ndarray:
        c = state_codes(sizes, q)
        pos = np.clip(np.searchsorted(codes[order], c), 0, max(len(order) - 1, 0))
        return np.where(codes[order][pos] == c, order[pos], -1) if len(order) else np.full(len(c), -1)

    return index


def problem_arrays(problem: Problem) -> dict[str, np.ndarray]:
    """The component arrays of a problem straight from its automata: ``next[c, q, e]`` = δ_c(σ_e, q), −1 where
    undefined, q for σ_e ∉ Σ_c; rows padded with −1 (unmarked) to max_c |Q_c|."""
    comps, sizes = problem.components, state_sizes(problem)
    nxt = np.full((len(comps), int(sizes.max()), len(problem.events)), -1, dtype=np.int32)
    marked = np.zeros(nxt.shape[:2], dtype=bool)
    for c, a in enumerate(comps):
        own = np.array([problem.event_index[e.name] for e in a.events])
        nxt[c, :a.num_states] = np.arange(a.num_states)[:, None]
        nxt[c, :a.num_states, own] = a.table().T
        marked[c, :a.num_states] = a.marked_mask()
    return {"next": nxt, "plant": np.arange(len(comps)) < len(problem.plants), "marked": marked,
            "initial": np.array([a.initial for a in comps], dtype=np.int32),
            "controllable": np.array([e.controllable for e in problem.events], dtype=bool)}


def plant_enabled(problem: Problem, q: np.ndarray) -> np.ndarray:
    """bool[n, |Σ|]: every plant with σ in its alphabet has δ(σ, q_c) defined (from the automata's tables)."""
    out = np.ones((q.shape[0], len(problem.events)), dtype=bool)
    for c, a in enumerate(problem.plants):
        glob = [problem.event_index[e.name] for e in a.events]
        out[:, glob] &= a.table()[q[:, c]] >= 0
    return out


def has_edge(sup: Supervisor) -> np.ndarray:
    """bool[|X|, |Σ|]: ξ(σ, x) is defined (from ``sup.transitions()``)."""
    src, ev, _ = sup.transitions()
    out = np.zeros((sup.controlled_states, len(sup.model.events)), dtype=bool)
    out[src, ev] = True
    return out


def explicit_psi(sup: Supervisor, q: np.ndarray) -> np.ndarray:
    """Ψ of an explicit supervisor per its contract, from ξ: 1 for σ ∈ Σu; on X, 1 where ξ has a σ-edge or the
    plant does not enable σ; 0 for σ ∈ Σc off X.  Checked against ``sup.psi`` on a sample of the states."""
    controllable = np.array([c for _, c in sup.model.events])
    x = row_index(sup)(q)
    inside = x >= 0
    out = np.broadcast_to(~controllable, (q.shape[0], controllable.shape[0])).copy()
    out[inside] |= has_edge(sup)[x[inside]] | ~plant_enabled(sup.problem, q[inside])
    sample = np.random.default_rng(0).choice(q.shape[0], min(q.shape[0], 200), replace=False)
    names = [n for n, _ in sup.model.events]
    assert [[sup.psi(n, s) for n in names] for s in q[sample].tolist()] == out[sample].tolist()
    return out


def bdd_truth(bdd, f, bits, q: np.ndarray) -> np.ndarray:
    """f at product states q via dd alone: the truth table of f over its support, from ``pick_iter``."""
    if f == bdd.true or f == bdd.false:
        return np.full(q.shape[0], f == bdd.true)
    where = {v: (c, len(names) - 1 - j) for c, names in enumerate(bits) for j, v in enumerate(names)}
    support = sorted(bdd.support(f))
    assert len(support) <= 20, "support too large for a truth table"
    truth = np.zeros(1 << len(support), dtype=bool)
    for a in bdd.pick_iter(f, care_vars=set(support)):
        truth[sum(int(a[v]) << k for k, v in enumerate(support))] = True
    index = sum(((q[:, where[v][0]] >> where[v][1]) & 1) << k for k, v in enumerate(support))
    return truth[index]


def in_states(sizes: np.ndarray, listed: np.ndarray, q: np.ndarray) -> np.ndarray:
    """q ∈ listed, row-wise."""
    return np.isin(state_codes(sizes, q), state_codes(sizes, listed))


def symbolic_psi(sup: Supervisor, q: np.ndarray, care: str = "controlled") -> np.ndarray:
    """The guards at q via dd; with ``care="all"`` conjoined with X (enumerated by dd's ``pick_iter``)."""
    bdd = sup.backend.bdd
    out = np.stack([bdd_truth(bdd, f, sup.state_bits, q) for f in sup.psi_functions()], axis=1)
    if care == "all":
        controllable = np.array([e.controllable for e in sup.problem.events])
        inside = in_states(state_sizes(sup.problem), sup.state_tuples(), q)
        out[:, controllable] &= inside[:, None]
    return out


def direct_psi(sup, q: np.ndarray, care: str = "controlled") -> np.ndarray:
    """Ψ at q straight from the supervisor; explicit supervisors always disable Σc off X."""
    return explicit_psi(sup, q) if sup.method == "explicit" else symbolic_psi(sup, q, care)


_jit_psi = jax.jit(jax.vmap(runtime.psi, in_axes=(None, 0)))


def jax_psi(t: tables.DESTables, q: np.ndarray, chunk: int = 1 << 16) -> np.ndarray:
    """runtime.psi on many states (jitted, vmapped, in chunks)."""
    return np.concatenate([np.asarray(_jit_psi(t, jax.numpy.asarray(q[i:i + chunk], jax.numpy.int32)))
                           for i in range(0, q.shape[0], chunk)])


def evaluate_nodes(nodes: tables.NodeTable, q: np.ndarray) -> np.ndarray:
    """A node table walked in numpy for the full L = num_vars steps (not the table's ``depth``)."""
    var, low, high = (np.asarray(a) for a in (nodes.var, nodes.low, nodes.high))
    bits = np.zeros((q.shape[0], nodes.num_vars + 1), dtype=bool)
    bits[:, :-1] = (q[:, np.asarray(nodes.var_comp)] >> np.asarray(nodes.var_bit)) & 1
    node = np.broadcast_to(np.asarray(nodes.roots), (q.shape[0], nodes.roots.shape[0])).copy()
    rows = np.arange(q.shape[0])[:, None]
    for _ in range(nodes.num_vars):
        node = np.where(bits[rows, var[node]], high[node], low[node])
    assert (node <= 1).all()
    return node == 1


def closed_loop_coreachable(sup: Supervisor) -> np.ndarray:
    """x ∈ X from which S reaches Xm (backward fixpoint over ξ, independent of the engine's trimming)."""
    src, _, dst = sup.transitions()
    co = np.asarray(sup.marked_rows(), dtype=bool).copy()
    while True:
        new = co.copy()
        new[src[co[dst]]] = True
        if (new == co).all():
            return co
        co = new


@pytest.fixture
def des() -> types.SimpleNamespace:
    """The helpers above, for the test modules of this directory."""
    return types.SimpleNamespace(state_sizes=state_sizes, all_states=all_states, random_states=random_states,
                                 in_states=in_states, state_codes=state_codes, row_index=row_index,
                                 plant_enabled=plant_enabled,
                                 problem_arrays=problem_arrays,
                                 has_edge=has_edge, explicit_psi=explicit_psi, bdd_truth=bdd_truth,
                                 direct_psi=direct_psi, jax_psi=jax_psi, evaluate_nodes=evaluate_nodes,
                                 closed_loop_coreachable=closed_loop_coreachable)
