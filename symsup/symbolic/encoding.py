"""Binary encoding of product states: the public variable layout.

The product state space is Q1 × … × Qk over ``problem.components`` (plants first, then specifications).
Component i with n_i states gets b_i = ⌈log2 n_i⌉ Boolean variables (none when n_i = 1); state q is written
in binary, most significant bit first, in ``current[0], current[1], …``; codes ≥ n_i are unused and excluded
by :meth:`Encoding.valid`.  Every current variable has a next-state copy, placed directly below it, so the
BDD levels read (top to bottom) ``c_a.b0, c_a.b0', c_a.b1, c_a.b1', …, c_b.b0, …`` for the component order
a, b, … chosen by :mod:`symsup.symbolic.ordering`.  Variable names are ``x{i}_{j}`` (current) and
``x{i}_{j}'`` (next) for component i (index into ``problem.components``) and bit j.

Levels can move if dynamic reordering is on; names never do, so consumers (guard compilers, lookup tables)
should go through :meth:`Encoding.assignment` / :attr:`ComponentVars.current` and ask the manager for levels.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from symsup.model.problem import Problem
from symsup.symbolic.backend import Backend, Node


@dataclass(frozen=True)
class ComponentVars:
    """The variables of one component: ``current[j]``/``next[j]`` hold bit j (MSB first) of its state."""

    index: int
    name: str
    num_states: int
    current: tuple[str, ...]
    next: tuple[str, ...]

    @property
    def bits(self) -> int:
        return len(self.current)

    def bit_values(self, q: int) -> tuple[bool, ...]:
        """The bits of state q, MSB first."""
        b = self.bits
        return tuple(bool((q >> (b - 1 - j)) & 1) for j in range(b))


def _bits_for(n: int) -> int:
    return max(0, (n - 1).bit_length())


class Encoding:
    """Variable layout of a problem's product state for a given component order."""

    def __init__(self, problem: Problem, order: Sequence[int]) -> None:
        comps = problem.components
        if sorted(order) != list(range(len(comps))):
            raise ValueError("order must be a permutation of the component indices")
        self.problem = problem
        self.order: tuple[int, ...] = tuple(order)
        self.components: tuple[ComponentVars, ...] = tuple(
            ComponentVars(i, a.name, a.num_states,
                          tuple(f"x{i}_{j}" for j in range(_bits_for(a.num_states))),
                          tuple(f"x{i}_{j}'" for j in range(_bits_for(a.num_states))))
            for i, a in enumerate(comps))
        self.variables: tuple[str, ...] = tuple(
            v for i in self.order for pair in zip(self.components[i].current, self.components[i].next)
            for v in pair)
        self.current_vars: tuple[str, ...] = tuple(v for i in self.order for v in self.components[i].current)
        self.next_vars: tuple[str, ...] = tuple(v for i in self.order for v in self.components[i].next)
        self._cubes: dict[tuple[int, int, bool], Node] = {}
        self.backend: Backend | None = None

    def bind(self, backend: Backend) -> None:
        """Attach the manager whose variables were declared from :attr:`variables`."""
        self.backend = backend
        self._cubes.clear()

    # -- BDDs of the encoding --------------------------------------------------------------------------------
    def code(self, comp: int, q: int, primed: bool = False) -> Node:
        """The cube "component ``comp`` is in state q" over its current (or next) variables."""
        key = (comp, q, primed)
        u = self._cubes.get(key)
        if u is None:
            b = self.backend
            cv = self.components[comp]
            names = cv.next if primed else cv.current
            u = b.true
            for name, bit in zip(reversed(names), reversed(cv.bit_values(q))):
                x = b.var(name)
                u = u & (x if bit else ~x)
            self._cubes[key] = u
        return u

    def valid(self, comp: int | None = None) -> Node:
        """Codes in use: ``code < n_i`` for component ``comp``, or for all components when None."""
        b = self.backend
        if comp is None:
            u = b.true
            for i in self.order:
                u = u & self.valid(i)
            return u
        cv = self.components[comp]
        n, bits = cv.num_states, cv.bits
        if n == 1 << bits:
            return b.true
        lt = b.false  # "x_j..x_{b-1} < n_j..n_{b-1}", built from the least significant bit up
        for j in reversed(range(bits)):
            x = b.var(cv.current[j])
            lt = (~x | lt) if (n >> (bits - 1 - j)) & 1 else (~x & lt)
        return lt

    def state(self, state: Sequence[int], primed: bool = False) -> Node:
        """The minterm of a product state tuple (one entry per component)."""
        u = self.backend.true
        for i in reversed(self.order):
            u = u & self.code(i, int(state[i]), primed)
        return u

    # -- assignments ------------------------------------------------------------------------------------------
    def assignment(self, state: Sequence[int]) -> dict[str, bool]:
        """Values of the current variables for a product state tuple."""
        out: dict[str, bool] = {}
        for cv in self.components:
            out.update(zip(cv.current, cv.bit_values(int(state[cv.index]))))
        return out

    def decode(self, assignment: Mapping[str, bool]) -> tuple[int, ...]:
        """The product state tuple of an assignment to (at least) the current variables."""
        out = []
        for cv in self.components:
            q = 0
            for name in cv.current:
                q = (q << 1) | int(bool(assignment[name]))
            out.append(q)
        return tuple(out)

    def describe(self) -> list[dict]:
        """The layout as plain data: per component (in level order) its name, states and variables."""
        return [{"component": self.components[i].index, "name": self.components[i].name,
                 "num_states": self.components[i].num_states, "current": list(self.components[i].current),
                 "next": list(self.components[i].next)} for i in self.order]
