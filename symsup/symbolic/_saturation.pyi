"""Type stub of the native saturation kernel (``_saturation.c``, built by ``setup.py``; see ``saturation.py``).

Node arguments are CUDD node pointers (``int(f) - 2`` of dd.cudd Functions the caller keeps alive).
"""
from collections.abc import Callable
from typing import Any

def bind(path: str, /) -> None:
    """Look up the CUDD API in dd.cudd's shared object ``path``."""

def fixpoint(true_fn: Any, bdd: Any, nvars: int, one: int, z: int, c: int, forward: bool, cur_index: list[int],
             next_index: list[int], cur_first: list[int], rels: list[int], written: list[list[int]],
             tops: list[int], tick: Callable[[int], object] | None, step: bool = ..., /) -> tuple[int, int]:
    """Node-local constrained saturation: (the referenced result node, the number of relation firings)."""

def release(true_fn: Any, bdd: Any, nvars: int, one: int, u: int, /) -> None:
    """Drop the reference :func:`fixpoint` returned with its result."""
