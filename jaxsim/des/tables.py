"""The lookup tables of a compiled supervisor and their evaluation in JAX.

A DES state is q = (q_0, …, q_{C−1}), q_c ∈ 0..|Q_c|−1 (:mod:`jaxsim.des.components` says what the components
are). :class:`DESTables` holds the component automata (``next[c, q, e]`` = δ_c(σ_e, q), −1 where undefined)
and Ψ(σ, q) ∈ {0, 1} (1 for every σ ∈ Σu) in one of two forms:

- :class:`DenseTable`: bit-packed rows, bit e % 32 of ``words[code(q), e // 32]`` is Ψ(σ_e, q), with the
  mixed-radix code code(q) = Σ_c q_c · stride_c, stride_c = Π_{c' > c, c' read} |Q_c'| over the components Ψ
  reads (stride 0 for the others);
- :class:`NodeTable`: a shared reduced ordered BDD over the bits of q, as flat arrays ``var``, ``low``,
  ``high`` (node 0 is ⊥, node 1 is ⊤, both self-loops on the sentinel variable L), one root per event;
  variable v is bit ``var_bit[v]`` of q_{var_comp[v]}. Every root-to-terminal path tests each variable at most
  once, so ``depth`` ≤ L steps reach a terminal.

Node tables are the supervisor's :class:`~symsup.supervisor.PsiNodes` (:func:`node_table`); dense tables
tabulate a node table (:func:`dense_from_nodes`).
"""
from __future__ import annotations

import dataclasses
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from symsup.supervisor import PsiNodes

DENSE_MAX_BYTES = 1 << 24
"""``form="auto"`` uses a :class:`DenseTable` when its words take at most this many bytes."""
CHUNK = 1 << 16
"""States per jitted evaluation in :func:`evaluate_nodes`."""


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


_psi_batch = jax.jit(jax.vmap(psi_nodes, in_axes=(None, 0)))


def evaluate_nodes(table: NodeTable, q: np.ndarray, chunk: int = CHUNK) -> np.ndarray:
    """``bool[n, |Σ|]``: Ψ(·, q_i) for the rows of ``q`` (``int[n, C]``), jitted and vmapped over blocks of
    ``chunk`` rows (the last one padded, so one compilation serves every block)."""
    n = q.shape[0]
    size = min(chunk, 1 << max(n - 1, 0).bit_length())
    out = np.zeros((n, table.roots.shape[0]), dtype=bool)
    block = np.zeros((size, q.shape[1]), dtype=np.int32)
    for start in range(0, n, size):
        stop = min(n, start + size)
        block[:stop - start] = q[start:stop]
        out[start:stop] = np.asarray(_psi_batch(table, block))[:stop - start]
    return out


# -- node tables ---------------------------------------------------------------------------------------------------
def node_table(nodes: PsiNodes, component: np.ndarray | None = None) -> NodeTable:
    """A supervisor's Ψ table read on DES states: model variable v is component ``component[v]`` (the identity
    when None), whose q is the code x_v − low_v the table tests. BDD variables that no node tests are dropped
    and the others renumbered 0..L−1 in order (so children still test later variables); terminals get L."""
    c = nodes.compacted()
    comp = c.var_comp if component is None else np.asarray(component, dtype=np.int64)[c.var_comp]
    j = (lambda a: jnp.asarray(a, dtype=jnp.int32))
    return NodeTable(var=j(c.var), low=j(c.low), high=j(c.high), roots=j(c.roots), var_comp=j(comp),
                     var_bit=j(c.var_bit), depth=j(_depth(c.var, c.low, c.high, c.roots)))


def _depth(var: np.ndarray, low: np.ndarray, high: np.ndarray, roots: np.ndarray) -> int:
    """Longest root-to-terminal path (internal nodes), processing variables bottom-up."""
    depth = np.zeros(var.shape[0], dtype=np.int64)
    for v in np.unique(var[2:])[::-1]:
        nodes = np.flatnonzero(var == v)
        depth[nodes] = 1 + np.maximum(depth[low[nodes]], depth[high[nodes]])
    return int(depth[roots].max(initial=0))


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


def read_sizes(sizes: np.ndarray, nodes: NodeTable) -> np.ndarray:
    """|Q_c| for the components some node reads, 1 for the others (Ψ does not depend on them)."""
    out = np.ones_like(sizes)
    comps = np.unique(np.asarray(nodes.var_comp))
    out[comps] = sizes[comps]
    return out


def dense_from_nodes(sizes: np.ndarray, nodes: NodeTable, chunk: int = 1 << 18) -> DenseTable:
    """Tabulate a :class:`NodeTable` on every combination of the components it reads (the others get stride
    0): the rows of codes k..k+chunk−1, decoded q_c = ⌊code / stride_c⌋ mod |Q_c|, by :func:`evaluate_nodes`."""
    radix = read_sizes(sizes, nodes)
    total = int(np.prod(radix.astype(object)))
    if total >= 2 ** 31:
        raise ValueError("dense table: more than 2^31 codes; use form='nodes'")
    full = mixed_radix_strides(radix)
    words = np.zeros((total, -(-int(nodes.roots.shape[0]) // 32)), dtype=np.uint32)
    for start in range(0, total, chunk):
        codes = np.arange(start, min(total, start + chunk), dtype=np.int64)
        words[start:start + codes.shape[0]] = pack_bits(evaluate_nodes(nodes, codes[:, None] // full % radix,
                                                                       chunk))
    strides = np.where(radix > 1, full, 0)
    return DenseTable(words=jnp.asarray(words), strides=jnp.asarray(strides.astype(np.int32)))
