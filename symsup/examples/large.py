"""A plant-wide model with more than 1,000 events and 100 components: a network of Small-Factory lines.

``factory_network(lines, length, capacity)``: ``lines`` production lines, each a chain of ``length`` machines
(Wonham's MACH: start α c, finish β u, break λ u, repair μ c) with a buffer of ``capacity`` between neighbours
and repair priority of each machine over its predecessor (the specifications of
:func:`symsup.examples.textbook.small_factory_chain`).  Consecutive lines share one repair crew for their last
machines: while line ℓ's last machine is down, line ℓ+1's last machine is not started (a specification on
λ, μ of the one and α of the other), which couples the lines into one problem.  The defaults give 1,000 events
and 730 components.
"""
from __future__ import annotations

from symsup.examples.textbook import buffer, machine
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def factory_network(lines: int = 10, length: int = 25, capacity: int = 2) -> Problem:
    """``lines`` × ``length`` machines, 4 events each; see the module docstring."""
    plants, specs = [], []
    for line in range(lines):
        ids = [f"{line}_{k}" for k in range(length)]
        plants += [machine(i) for i in ids]
        for a, b in zip(ids, ids[1:]):
            specs.append(buffer(f"B{a}", [f"b{a}"], [f"a{b}"], capacity, {f"b{a}": False, f"a{b}": True}))
            specs.append(Automaton.build(f"BR{a}", {f"l{b}": False, f"m{b}": True, f"m{a}": True},
                                         [("0", f"l{b}", "1"), ("1", f"m{b}", "0"), ("0", f"m{a}", "0")],
                                         "0", ["0", "1"]))
        if line > 0:
            prev, last = f"{line - 1}_{length - 1}", ids[-1]
            specs.append(Automaton.build(f"CREW{line}", {f"l{prev}": False, f"m{prev}": True, f"a{last}": True},
                                         [("up", f"l{prev}", "down"), ("down", f"m{prev}", "up"),
                                          ("up", f"a{last}", "up")], "up", ["up", "down"]))
    return Problem(plants, specs)
