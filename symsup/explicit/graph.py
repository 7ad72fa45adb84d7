"""An explicit product graph: the input of the supC fixpoint, whatever the model language.

States 0..n−1 of the reachable product G ‖ E (or of an enumerated EFA), with x0 = ``initial``. The edges are
those both the plant and the specification allow; ``bad[x]`` marks states that must not be reached at all: a
plant-enabled uncontrollable event that the specification disables (or, for CIF, a violated state invariant).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(eq=False)
class ProductGraph:
    """Edges as parallel arrays ``src[i] --event[i]--> dst[i]``; ``controllable[e]`` says σ_e ∈ Σc."""

    num_states: int
    initial: int
    src: np.ndarray
    event: np.ndarray
    dst: np.ndarray
    marked: np.ndarray
    bad: np.ndarray
    controllable: np.ndarray

    @property
    def num_edges(self) -> int:
        return int(self.src.shape[0])
