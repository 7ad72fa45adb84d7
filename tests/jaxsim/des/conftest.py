"""Reference evaluations of Ψ and of the controlled behaviour that do not go through jaxsim.des."""
from __future__ import annotations

import types

import jax
import numpy as np
import pytest

from jaxsim.des import runtime, tables
from symsup.supervisor import ExplicitSupervisor
from symsup.symbolic.supervisor import SymbolicSupervisor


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


def explicit_psi(sup: ExplicitSupervisor, q: np.ndarray) -> np.ndarray:
    """Ψ from the supervisor's own arrays: ExplicitSupervisor.psi on X, controllable events disabled outside X."""
    sizes = tables.state_sizes(sup.problem)
    x_codes = state_codes(sizes, np.asarray(sup.state_tuples))
    order = np.argsort(x_codes)
    codes = state_codes(sizes, q)
    pos = np.clip(np.searchsorted(x_codes[order], codes), 0, len(order) - 1)
    inside = x_codes[order][pos] == codes
    controllable = np.array([e.controllable for e in sup.problem.events])
    out = np.broadcast_to(~controllable, (q.shape[0], controllable.shape[0])).copy()
    out[inside] |= ~sup.disabled[order[pos[inside]]]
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


def symbolic_psi(sup: SymbolicSupervisor, q: np.ndarray, care: str = "controlled") -> np.ndarray:
    """The guards at q via dd; with ``care="all"`` conjoined with X (enumerated by dd's ``pick_iter``)."""
    bdd = sup.backend.bdd
    out = np.stack([bdd_truth(bdd, f, sup.state_bits, q) for f in sup.psi_functions()], axis=1)
    if care == "all":
        controllable = np.array([e.controllable for e in sup.problem.events])
        inside = in_states(tables.state_sizes(sup.problem), sup.state_tuples(), q)
        out[:, controllable] &= inside[:, None]
    return out


def direct_psi(sup, q: np.ndarray, care: str = "controlled") -> np.ndarray:
    """Ψ at q straight from the supervisor; explicit supervisors always disable Σc off X."""
    return explicit_psi(sup, q) if isinstance(sup, ExplicitSupervisor) else symbolic_psi(sup, q, care)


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


def closed_loop_coreachable(sup: ExplicitSupervisor) -> np.ndarray:
    """x ∈ X from which S reaches Xm (backward fixpoint over ξ, independent of the engine's trimming)."""
    nxt = np.asarray(sup.next)
    co = np.asarray(sup.marked, dtype=bool).copy()
    while True:
        new = co | np.any((nxt >= 0) & co[np.maximum(nxt, 0)], axis=1)
        if (new == co).all():
            return co
        co = new


@pytest.fixture
def des() -> types.SimpleNamespace:
    """The helpers above, for the test modules of this directory."""
    return types.SimpleNamespace(all_states=all_states, random_states=random_states, in_states=in_states,
                                 state_codes=state_codes, explicit_psi=explicit_psi, bdd_truth=bdd_truth,
                                 direct_psi=direct_psi, jax_psi=jax_psi, evaluate_nodes=evaluate_nodes,
                                 closed_loop_coreachable=closed_loop_coreachable)
