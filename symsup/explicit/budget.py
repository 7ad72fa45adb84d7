"""The explicit engine's resource budget: memory (estimated from the states and transitions held), states, time.

The engine refuses a model only when its reachable part does not fit: the estimate
``states · bytes_per_state + transitions · EDGE_BYTES + fixed`` (rows, index, fixpoint working arrays) must stay
within ``max_bytes`` (default: half the physical memory), the number of states within ``max_states`` when it
is given, and the wall time within ``time_limit``. Each limit raises :class:`~symsup.errors.BudgetExceeded`.
The time is checked before every step that grows with the model (a block of initial candidates or of the
enumeration, an event of the general path, each linear-time step of a fixpoint pass, a block of the
supervisor's transitions), so the limit is overshot by one such step at most.
"""
from __future__ import annotations

import os
import time

from symsup.errors import BudgetExceeded

EDGE_BYTES = 80
"""Per transition: source, event and target (20 bytes), their concatenation and the fixpoint's CSR arrays."""
STATE_BYTES = 48
"""Per state besides its row and index entry: marks and renumbering in the fixpoint and the supervisor."""


def physical_memory() -> int:
    """Bytes of physical memory (``os.sysconf``)."""
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


class Budget:
    """Limits of one synthesis run; ``check_*`` raise :class:`BudgetExceeded` when one is exceeded."""

    def __init__(self, max_states: int | None = None, max_bytes: int | None = None,
                 time_limit: float | None = None) -> None:
        self.max_states = max_states
        self.max_bytes = physical_memory() // 2 if max_bytes is None else max_bytes
        self.time_limit = time_limit
        self.deadline = None if time_limit is None else time.monotonic() + time_limit

    def check_size(self, states: int, edges: int, bytes_per_state: int, fixed_bytes: int = 0) -> None:
        """``states`` states and ``edges`` transitions held, each state taking ``bytes_per_state``."""
        if self.max_states is not None and states > self.max_states:
            raise BudgetExceeded(f"explicit: more than {self.max_states} states (raise max_states, or use "
                                 "--method symbolic)")
        need = states * (bytes_per_state + STATE_BYTES) + edges * EDGE_BYTES + fixed_bytes
        if need > self.max_bytes:
            raise BudgetExceeded(f"explicit: the state space needs more than the memory budget of "
                                 f"{_size(self.max_bytes)} ({states} states and {edges} transitions so far, "
                                 f"about {_size(need)}); use --method symbolic")

    def check_time(self, during: str) -> None:
        if self.deadline is not None and time.monotonic() > self.deadline:
            raise BudgetExceeded(f"explicit: time limit of {self.time_limit:g} s exceeded during {during}")


def _size(n: int) -> str:
    return f"{n / 2 ** 30:.2f} GiB" if n >= 2 ** 30 else f"{n / 2 ** 20:.1f} MiB" if n >= 2 ** 20 else f"{n} bytes"
