"""Ψ of an explicit supervisor as a shared ROBDD (:class:`symsup.supervisor.PsiNodes`), built level by level.

The BDD variables are the bits of the variable codes c_v = x_v − low_v: ⌈log2 size_v⌉ bits per variable, most
significant first, variables in model order. For listed states x_i (codes ``codes[i]``), the function of
event e is Ψ_e(c) = always[e] ∨ ∃i (c = codes[i] ∧ allowed[i, e]).
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from symsup.supervisor import PsiNodes


def variable_bits(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(var_comp, var_bit): BDD variable k is bit ``var_bit[k]`` of the code of variable ``var_comp[k]``."""
    comp = [c for c, n in enumerate(sizes.tolist()) for _ in range((int(n) - 1).bit_length())]
    bit = [b for n in sizes.tolist() for b in reversed(range((int(n) - 1).bit_length()))]
    return np.array(comp, dtype=np.int64), np.array(bit, dtype=np.int64)


def psi_nodes_from_rows(sizes: np.ndarray, codes: np.ndarray, allowed: np.ndarray, always: np.ndarray,
                        care: Literal["all", "listed"] = "all") -> PsiNodes:
    """Ψ_e (module docstring) as one shared ROBDD over :func:`variable_bits` (untested variables dropped).

    ``care="all"``: exactly Ψ_e, so Ψ_e = always[e] off the listed states. ``care="listed"``: equal to it on
    the listed states only; where one branch of the code tree holds no listed state the test is dropped and the
    other branch taken (a restrict to the listed states: fewer nodes, shorter paths). The prefixes of the codes
    form the code tree of the listed states; bottom-up, a prefix's node is its child when both children agree,
    else the unique node (bit, low, high) of its level.
    """
    if care not in ("all", "listed"):
        raise ValueError(f"unknown care set {care!r} (choose from all, listed)")
    var_comp, var_bit = variable_bits(np.asarray(sizes))
    nv, n, ne = var_comp.shape[0], codes.shape[0], always.shape[0]
    var, low, high = [np.full(2, nv)], [np.arange(2)], [np.arange(2)]
    member = allowed.T & ~always[:, None]
    if not member.any():  # also when nothing is listed
        return PsiNodes(np.concatenate(var), np.concatenate(low), np.concatenate(high), always,
                        var_comp, var_bit).compacted()
    bits = (codes[:, var_comp].astype(np.int64) >> var_bit) & 1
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
        width = int(keys[-1]) // 2 + 1
        lo, hi = np.full((ne, width), absent, dtype=np.int64), np.full((ne, width), absent, dtype=np.int64)
        zero = keys % 2 == 0
        lo[:, keys[zero] // 2], hi[:, keys[~zero] // 2] = node[:, zero], node[:, ~zero]
        lo, hi = np.where(lo < 0, hi, lo), np.where(hi < 0, lo, hi)
        split = lo != hi
        pair, inverse = np.unique(lo[split] * count + hi[split], return_inverse=True)
        node = lo.copy()
        node[split] = count + inverse
        var.append(np.full(pair.shape[0], d))
        lo_child, hi_child = np.divmod(pair, count)
        low.append(lo_child)
        high.append(hi_child)
        count += pair.shape[0]
    roots = np.where(always, 1, node[:, 0])
    return PsiNodes(np.concatenate(var), np.concatenate(low), np.concatenate(high), roots,
                    var_comp, var_bit).compacted()
