"""Compile a supervisor (S, Ψ) for G = G1 ‖ … ‖ Gn and E = E1 ‖ … ‖ Em into JAX lookup tables.

Components c = 0..C−1 are ``problem.components`` (plants, then specifications), with state sets Q_c = 0..|Q_c|−1;
events e = 0..|Σ|−1 are ``problem.events``. A product state is q = (q_0, …, q_{C−1}).

- Transitions: ``next[c, q, e]`` = δ_c(σ_e, q), −1 where undefined, q where σ_e ∉ Σ_c (self-loop); rows padded
  to max_c |Q_c|.
- Ψ(σ, q) ∈ {0, 1}, 1 for every σ ∈ Σu, in one of two forms:
  - :class:`DenseTable`: bit-packed rows, bit e % 32 of ``words[code(q), e // 32]`` is Ψ(σ_e, q), with the
    mixed-radix code code(q) = Σ_c q_c · stride_c, stride_c = Π_{c' > c} |Q_c'| over the components Ψ reads
    (stride 0 for the others);
  - :class:`NodeTable`: a shared reduced ordered BDD over the state bits, as flat arrays ``var``, ``low``,
    ``high`` (complemented edges resolved; node 0 is ⊥, node 1 is ⊤, both self-loops on the sentinel variable
    L), one root per event; variable v is bit ``var_bit[v]`` of q_{var_comp[v]}. Every root-to-terminal path
    tests each variable at most once, so L steps reach a terminal.

Ψ is exact on the controlled states X (``ExplicitSupervisor.psi``, or the symbolic engine's guards); off X it
is either left free, for the smallest tables (``care="controlled"``), or 0 for every σ ∈ Σc (``care="all"``).
"""
from __future__ import annotations

import dataclasses
import functools
from typing import Any, Literal, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from symsup.model.problem import Problem
from symsup.supervisor import ExplicitSupervisor, Supervisor
from symsup.symbolic.supervisor import SymbolicSupervisor

DENSE_MAX_BYTES = 1 << 24
"""``form="auto"`` uses a :class:`DenseTable` when its words take at most this many bytes."""


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class DenseTable:
    """Ψ as bit-packed rows ``words[code(q), w]`` (uint32), code(q) = Σ_c q_c · strides[c]."""

    words: jax.Array
    strides: jax.Array


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class NodeTable:
    """Ψ as a shared ROBDD: node n tests bit ``var_bit[var[n]]`` of q_{var_comp[var[n]]}; roots[e] is Ψ(σ_e, ·).

    Nodes 0 (⊥) and 1 (⊤) have ``var = L`` (= len(var_comp)) and point to themselves. Children test later
    variables than their parents, so ``depth`` (≤ L), the most internal nodes on any root-to-terminal path, is
    the number of steps that reaches a terminal from every root.
    """

    var: jax.Array
    low: jax.Array
    high: jax.Array
    roots: jax.Array
    var_comp: jax.Array
    var_bit: jax.Array
    depth: jax.Array

    @property
    def num_nodes(self) -> int:
        return int(self.var.shape[0])

    @property
    def num_vars(self) -> int:
        return int(self.var_comp.shape[0])


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class DESTables:
    """Everything the runtime reads: component automata padded to a common |Q|, and Ψ.

    ``next[c, q, e]`` as above; ``plant[c]`` says component c is a plant (else a specification);
    ``marked[c, q]`` says q ∈ Qm_c; ``initial[c]`` = q0_c; ``controllable[e]`` says σ_e ∈ Σc.
    """

    next: jax.Array
    plant: jax.Array
    marked: jax.Array
    initial: jax.Array
    controllable: jax.Array
    psi: DenseTable | NodeTable


def table_bytes(tree: Any) -> int:
    """Bytes held by the arrays of a pytree (a Ψ table or a whole :class:`DESTables`)."""
    return int(sum(np.asarray(x).nbytes for x in jax.tree_util.tree_leaves(tree)))


# -- components --------------------------------------------------------------------------------------------------
def state_sizes(problem: Problem) -> np.ndarray:
    """|Q_c| per component."""
    return np.array([a.num_states for a in problem.components], dtype=np.int64)


def component_arrays(problem: Problem) -> dict[str, np.ndarray]:
    """``next``, ``plant``, ``marked``, ``initial``, ``controllable`` of :class:`DESTables` as numpy arrays."""
    comps, index = problem.components, problem.event_index
    qmax, ne = int(state_sizes(problem).max()), len(problem.events)
    nxt = np.full((len(comps), qmax, ne), -1, dtype=np.int32)
    marked = np.zeros((len(comps), qmax), dtype=bool)
    for c, a in enumerate(comps):
        q = np.arange(a.num_states, dtype=np.int32)
        nxt[c, :a.num_states, :] = q[:, None]
        glob = np.array([index[e.name] for e in a.events], dtype=np.int64)
        nxt[c, :a.num_states, glob] = a.table().T
        marked[c, :a.num_states] = a.marked_mask()
    return {"next": nxt, "plant": np.arange(len(comps)) < len(problem.plants), "marked": marked,
            "initial": np.array([a.initial for a in comps], dtype=np.int32),
            "controllable": np.array([e.controllable for e in problem.events], dtype=bool)}


# -- dense tables --------------------------------------------------------------------------------------------------
def mixed_radix_strides(sizes: np.ndarray) -> np.ndarray:
    """stride_c = Π_{c' > c} |Q_c'| (int64), so code(q) = Σ_c q_c · stride_c ranges over 0..Π_c |Q_c| − 1."""
    return np.concatenate([np.cumprod(sizes[::-1])[::-1][1:], [1]]).astype(np.int64)


def dense_bytes(sizes: np.ndarray, num_events: int) -> int:
    """Bytes of the words of a :class:`DenseTable` for these component sizes (Python ints: no overflow)."""
    codes = 1
    for s in sizes.tolist():
        codes *= int(s)
    return codes * -(-num_events // 32) * 4


def pack_bits(bits: np.ndarray) -> np.ndarray:
    """bool[..., E] → uint32[..., ⌈E/32⌉], bit e % 32 of word e // 32 = bits[..., e]."""
    ne = bits.shape[-1]
    nw = -(-ne // 32)
    padded = np.zeros(bits.shape[:-1] + (nw * 32,), dtype=bool)
    padded[..., :ne] = bits
    return np.packbits(padded, axis=-1, bitorder="little").view("<u4").astype(np.uint32)


def dense_from_states(sizes: np.ndarray, states: np.ndarray, allowed: np.ndarray,
                      always: np.ndarray) -> DenseTable:
    """Ψ(σ_e, q) = always[e] ∨ (q = states[i] ∧ allowed[i, e]) as a :class:`DenseTable`.

    ``states`` is int[n, C] (distinct product states), ``allowed`` bool[n, E], ``always`` bool[E].
    """
    strides = mixed_radix_strides(sizes)
    if int(np.prod(sizes.astype(object))) >= 2 ** 31:
        raise ValueError("dense table: more than 2^31 codes; use form='nodes'")
    words = np.broadcast_to(pack_bits(always), (int(np.prod(sizes)), -(-always.shape[0] // 32))).copy()
    if states.shape[0]:
        codes = states.astype(np.int64) @ strides
        words[codes] |= pack_bits(allowed | always)
    return DenseTable(words=jnp.asarray(words), strides=jnp.asarray(strides.astype(np.int32)))


def read_sizes(sizes: np.ndarray, nodes: NodeTable) -> np.ndarray:
    """|Q_c| for the components some node reads, 1 for the others (Ψ does not depend on them)."""
    out = np.ones_like(sizes)
    comps = np.unique(np.asarray(nodes.var_comp))
    out[comps] = sizes[comps]
    return out


def dense_from_nodes(sizes: np.ndarray, nodes: NodeTable, chunk: int = 1 << 18) -> DenseTable:
    """Tabulate a :class:`NodeTable` on every combination of the components it reads (the others get stride
    0), in chunks of codes, with :func:`psi_nodes`."""
    radix = read_sizes(sizes, nodes)
    strides = np.where(radix > 1, mixed_radix_strides(radix), 0)
    total = int(np.prod(radix.astype(object)))
    if total >= 2 ** 31:
        raise ValueError("dense table: more than 2^31 codes; use form='nodes'")
    ne = int(nodes.roots.shape[0])
    words = np.zeros((total, -(-ne // 32)), dtype=np.uint32)
    for start in range(0, total, chunk):
        stop = min(total, start + chunk)
        words[start:stop] = np.asarray(_tabulate(nodes, mixed_radix_strides(radix).astype(np.int32),
                                                 radix.astype(np.int32), start, chunk))[:stop - start]
    return DenseTable(words=jnp.asarray(words), strides=jnp.asarray(strides.astype(np.int32)))


@functools.partial(jax.jit, static_argnums=4)
def _tabulate(nodes: NodeTable, strides: jax.Array, sizes: jax.Array, start: jax.Array, n: int) -> jax.Array:
    """Packed Ψ rows of codes start..start+n−1 (codes past the end wrap around and are discarded)."""
    codes = (start + jnp.arange(n)) % jnp.prod(sizes)
    bits = jax.vmap(psi_nodes, in_axes=(None, 0))(nodes, (codes[:, None] // strides) % sizes)
    ne = bits.shape[1]
    bits = jnp.pad(bits, ((0, 0), (0, -ne % 32))).reshape(n, -1, 32).astype(jnp.uint32)
    return jnp.sum(bits << jnp.arange(32, dtype=jnp.uint32), axis=2, dtype=jnp.uint32)


# -- evaluation ----------------------------------------------------------------------------------------------------
def psi_dense(table: DenseTable, q: jax.Array, num_events: int) -> jax.Array:
    """Ψ(·, q): bit e % 32 of words[Σ_c q_c · stride_c, e // 32]."""
    row = table.words[jnp.dot(q, table.strides)]
    e = jnp.arange(num_events)
    return ((row[e // 32] >> (e % 32).astype(jnp.uint32)) & 1).astype(bool)


def psi_nodes(table: NodeTable, q: jax.Array) -> jax.Array:
    """Ψ(·, q): from every root, ``depth`` steps n ← high[n] if bit var_bit[var[n]] of q_{var_comp[var[n]]} else
    low[n] (terminals stay put); Ψ(σ_e, q) = [n_e = 1]."""
    bits = jnp.append((q[table.var_comp] >> table.var_bit) & 1, 0).astype(bool)

    def body(_, node):
        return jnp.where(bits[table.var[node]], table.high[node], table.low[node])

    return jax.lax.fori_loop(0, table.depth, body, table.roots) == 1


# -- node tables ---------------------------------------------------------------------------------------------------
def _node_table(var: np.ndarray, low: np.ndarray, high: np.ndarray, roots: np.ndarray,
                var_comp: np.ndarray, var_bit: np.ndarray) -> NodeTable:
    """Drop variables no node tests, renumber the rest 0..L−1 and set the terminals' sentinel to L."""
    used = np.unique(var[2:])
    remap = np.zeros(var_comp.shape[0] + 1, dtype=np.int32)
    remap[used] = np.arange(used.shape[0], dtype=np.int32)
    new_var = remap[var].astype(np.int32)
    new_var[:2] = used.shape[0]
    j = jnp.asarray
    return NodeTable(var=j(new_var), low=j(low.astype(np.int32)), high=j(high.astype(np.int32)),
                     roots=j(roots.astype(np.int32)), var_comp=j(var_comp[used].astype(np.int32)),
                     var_bit=j(var_bit[used].astype(np.int32)), depth=j(_depth(new_var, low, high, roots)))


def _depth(var: np.ndarray, low: np.ndarray, high: np.ndarray, roots: np.ndarray) -> np.int32:
    """Longest root-to-terminal path (internal nodes), processing variables bottom-up."""
    depth = np.zeros(var.shape[0], dtype=np.int64)
    for v in np.unique(var[2:])[::-1]:
        nodes = np.flatnonzero(var == v)
        depth[nodes] = 1 + np.maximum(depth[low[nodes]], depth[high[nodes]])
    return np.int32(depth[roots].max(initial=0))


def state_bits(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The variable layout of explicit supervisors: per component ⌈log2 |Q_c|⌉ bits, most significant first.

    Returns (var_comp, var_bit) over all variables, component-major.
    """
    comp = [c for c, n in enumerate(sizes.tolist()) for _ in range((int(n) - 1).bit_length())]
    bit = [b for n in sizes.tolist() for b in reversed(range((int(n) - 1).bit_length()))]
    return np.array(comp, dtype=np.int64), np.array(bit, dtype=np.int64)


def node_table_from_states(sizes: np.ndarray, states: np.ndarray, allowed: np.ndarray, always: np.ndarray,
                           care: Literal["all", "listed"] = "all") -> NodeTable:
    """Ψ(σ_e, q) = always[e] ∨ (q = states[i] ∧ allowed[i, e]) as a shared ROBDD (see :func:`state_bits`).

    ``care="all"``: exactly that function, so Ψ(σ_e, q) = always[e] off the listed states. ``care="listed"``:
    equal to it on the listed states only; wherever one branch of the code tree holds no listed state the
    test is dropped and the other branch taken (a restrict to the listed states: fewer nodes, shorter paths).
    Built level by level in numpy: the prefixes of the state codes form the code tree of the listed states;
    bottom-up, a prefix's node is its child when both children agree, else the unique node (v, low, high) of
    its level.
    """
    if care not in ("all", "listed"):
        raise ValueError(f"unknown care set {care!r} (choose from all, listed)")
    var_comp, var_bit = state_bits(sizes)
    nv, n, ne = var_comp.shape[0], states.shape[0], always.shape[0]
    var, low, high = [np.full(2, nv)], [np.arange(2)], [np.arange(2)]
    member = allowed.T & ~always[:, None]
    if n == 0 or not member.any():
        roots = always.astype(np.int64)
        return _node_table(np.concatenate(var), np.concatenate(low), np.concatenate(high), roots,
                           var_comp, var_bit)
    bits = (states[:, var_comp] >> var_bit) & 1
    prefix, parents = np.zeros(n, dtype=np.int64), []
    for d in range(nv):
        keys, prefix = np.unique(prefix * 2 + bits[:, d], return_inverse=True)
        parents.append(keys)
    node = np.zeros((ne, prefix.max() + 1), dtype=np.int64)
    node[:, prefix] = member
    absent = 0 if care == "all" else -1
    count = 2
    for d in reversed(range(nv)):
        keys = parents[d]
        width = int(keys[-1] // 2) + 1
        lo, hi = np.full((ne, width), absent, dtype=np.int64), np.full((ne, width), absent, dtype=np.int64)
        zero = keys % 2 == 0
        lo[:, keys[zero] // 2], hi[:, keys[~zero] // 2] = node[:, zero], node[:, ~zero]
        lo, hi = np.where(lo < 0, hi, lo), np.where(hi < 0, lo, hi)
        split = lo != hi
        pair, inverse = np.unique(lo[split] * count + hi[split], return_inverse=True)
        node = lo.copy()
        node[split] = count + inverse
        var.append(np.full(pair.shape[0], d))
        low.append(pair // count)
        high.append(pair % count)
        count += pair.shape[0]
    roots = np.where(always, 1, node[:, 0])
    return _node_table(np.concatenate(var), np.concatenate(low), np.concatenate(high), roots, var_comp, var_bit)


def node_table_from_bdds(bdd: Any, functions: Sequence[Any], bits: Sequence[Sequence[str]]) -> NodeTable:
    """Export BDDs of ``dd.cudd`` or ``dd.autoref`` as one shared :class:`NodeTable`.

    ``functions[e]`` is Ψ(σ_e, ·); ``bits[c]`` names the variables of q_c's binary code, most significant
    first (``symsup.symbolic``'s ``ComponentVars.current``). A node f with variable v and children (low, high)
    denotes ite(v, high, low), negated when ``f.negated`` (a complemented edge); each exported node is one such
    resolved function.
    """
    where = {name: (c, len(names) - 1 - j) for c, names in enumerate(bits) for j, name in enumerate(names)}
    names = sorted(where, key=bdd.level_of_var)
    index = {name: i for i, name in enumerate(names)}
    var_comp = np.array([where[v][0] for v in names], dtype=np.int64)
    var_bit = np.array([where[v][1] for v in names], dtype=np.int64)
    memo = {int(bdd.false): 0, int(bdd.true): 1}
    var, low, high = [len(names)] * 2, [0, 1], [0, 1]
    roots = []
    for f in functions:
        stack = [f]
        while stack:
            g = stack[-1]
            if int(g) in memo:
                stack.pop()
                continue
            if g.var not in index:
                raise ValueError(f"BDD variable {g.var!r} is not a state bit of any component")
            lo, hi = (~g.low, ~g.high) if g.negated else (g.low, g.high)
            todo = [u for u in (lo, hi) if int(u) not in memo]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()
            memo[int(g)] = len(var)
            var.append(index[g.var])
            low.append(memo[int(lo)])
            high.append(memo[int(hi)])
        roots.append(memo[int(f)])
    return _node_table(np.array(var), np.array(low), np.array(high), np.array(roots), var_comp, var_bit)


def pad_nodes(nodes: NodeTable, num_nodes: int, num_vars: int) -> NodeTable:
    """The same Ψ with ``num_nodes`` nodes and ``num_vars`` variables (unused ones are idle terminals)."""
    if num_nodes < nodes.num_nodes or num_vars < nodes.num_vars:
        raise ValueError("pad_nodes: cannot shrink a node table")
    extra = num_nodes - nodes.num_nodes
    var = np.asarray(nodes.var).copy()
    var[var == nodes.num_vars] = num_vars
    j = jnp.asarray
    ids = np.arange(nodes.num_nodes, num_nodes, dtype=np.int32)
    pad_v = np.zeros(num_vars - nodes.num_vars, dtype=np.int32)
    return NodeTable(var=j(np.concatenate([var, np.full(extra, num_vars, dtype=np.int32)])),
                     low=j(np.concatenate([np.asarray(nodes.low), ids])),
                     high=j(np.concatenate([np.asarray(nodes.high), ids])), roots=nodes.roots,
                     var_comp=j(np.concatenate([np.asarray(nodes.var_comp), pad_v])),
                     var_bit=j(np.concatenate([np.asarray(nodes.var_bit), pad_v])), depth=nodes.depth)


# -- supervisors ---------------------------------------------------------------------------------------------------
def compile_supervisor(sup: Supervisor, form: Literal["auto", "dense", "nodes"] = "auto",
                       care: Literal["controlled", "all"] = "controlled",
                       dense_max_bytes: int = DENSE_MAX_BYTES) -> DESTables:
    """The :class:`DESTables` of an explicit or symbolic supervisor with controlled states X.

    ``care="controlled"``: Ψ is exact on X, where the closed loop lives, and free elsewhere (explicit: the node
    table restricted to X; symbolic: the engine's guards as they are); a dense table then tabulates the node
    table over the components it reads only. ``care="all"``: Ψ(σ, q) = 0 for σ ∈ Σc and q ∉ X (symbolic: the
    guards conjoined with X), so Ψ reads every component. ``form="auto"`` picks the dense table when its words
    take at most ``dense_max_bytes``, else the node table.
    """
    if care not in ("controlled", "all"):
        raise ValueError(f"unknown care set {care!r} (choose from controlled, all)")
    arrays = component_arrays(sup.problem)
    sizes = state_sizes(sup.problem)
    if form not in ("auto", "dense", "nodes"):
        raise ValueError(f"unknown table form {form!r} (choose from auto, dense, nodes)")
    ne = len(sup.problem.events)
    if isinstance(sup, ExplicitSupervisor) and care == "all":
        args = (sizes, np.asarray(sup.state_tuples, dtype=np.int64), ~np.asarray(sup.disabled, dtype=bool),
                ~arrays["controllable"])
        dense = form == "dense" or (form == "auto" and dense_bytes(sizes, ne) <= dense_max_bytes)
        psi = dense_from_states(*args) if dense else node_table_from_states(*args, care="all")
    else:
        psi = _nodes(sup, arrays["controllable"], sizes, care)
        if form == "dense" or (form == "auto" and dense_bytes(read_sizes(sizes, psi), ne) <= dense_max_bytes):
            psi = dense_from_nodes(sizes, psi)
    return DESTables(psi=psi, **{k: jnp.asarray(v) for k, v in arrays.items()})


def _nodes(sup: Supervisor, controllable: np.ndarray, sizes: np.ndarray, care: str) -> NodeTable:
    """The node table of Ψ (explicit with ``care="controlled"``, or symbolic)."""
    if isinstance(sup, ExplicitSupervisor):
        return node_table_from_states(sizes, np.asarray(sup.state_tuples, dtype=np.int64),
                                      ~np.asarray(sup.disabled, dtype=bool), ~controllable, care="listed")
    if isinstance(sup, SymbolicSupervisor):
        functions = sup.psi_functions()
        if care == "all":
            functions = [f & sup.controlled if c else f for f, c in zip(functions, controllable)]
        return node_table_from_bdds(sup.backend.bdd, functions, sup.state_bits)
    raise TypeError(f"compile_supervisor: unsupported supervisor type {type(sup).__name__}")
