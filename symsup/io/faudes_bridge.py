"""Conversion to and from libFAUDES (PyPI ``faudes``), the trusted peer of the differential tests and
benchmarks.  ``faudes`` is an optional (test/benchmark) dependency, imported on first use."""
from __future__ import annotations

from typing import Mapping, Sequence

from symsup.io.gen import parse_gen

from symsup.model.automaton import Automaton


def _faudes():
    import faudes  # noqa: PLC0415 — optional dependency
    faudes.Verbosity(0) if hasattr(faudes, "Verbosity") else None
    return faudes


def to_faudes(a: Automaton):
    """``a`` as a ``faudes.System`` (states by index only, events with their controllability)."""
    faudes = _faudes()
    g = faudes.System()
    g.Name(a.name)
    ev = []
    for e in a.events:
        (g.InsControllableEvent if e.controllable else g.InsUncontrollableEvent)(e.name)
        ev.append(g.EventIndex(e.name))
    idx = [g.InsState() for _ in a.states]
    for s, e, d in a.transitions:
        g.SetTransition(idx[s], ev[e], idx[d])
    g.SetInitState(idx[a.initial])
    for q in a.marked:
        g.SetMarkedState(idx[q])
    return g


def from_faudes(g, controllability: Mapping[str, bool] | None = None) -> Automaton:
    """A deterministic ``faudes`` generator as an :class:`Automaton`, through its ``.gen`` text.

    An empty generator (an empty supervisor) becomes a one-state automaton with no transitions or marking.
    """
    if g.InitStatesEmpty():
        return Automaton(g.Name(), (), ("empty",), 0, frozenset(), (), True)
    return parse_gen(g.ToString(), f"<faudes {g.Name()}>", controllability)


def supcon(plants: Sequence[Automaton], specs: Sequence[Automaton]):
    """libFAUDES' supC: ``SupCon(G, E')`` with G = ‖ plants and E' the specification lifted to Σ_G
    (``InvProject``, since SupCon wants equal alphabets).  Returns the ``faudes.System`` result."""
    faudes = _faudes()
    plant = to_faudes(plants[0])
    for p in plants[1:]:
        out = faudes.System()
        faudes.Parallel(plant, to_faudes(p), out)
        plant = out
    spec = to_faudes(specs[0]) if specs else _full(plant)
    for s in specs[1:]:
        out = faudes.System()
        faudes.Parallel(spec, to_faudes(s), out)
        spec = out
    faudes.InvProject(spec, plant.Alphabet())
    result = faudes.System()
    faudes.SupCon(plant, spec, result)
    return result


def _full(plant):
    """The specification Σ* (one marked state with all self loops), for problems without specifications."""
    faudes = _faudes()
    g = faudes.System()
    x = g.InsInitState()
    g.SetMarkedState(x)
    for e in plant.Alphabet():
        g.InsEvent(plant.EventName(e))
        g.SetTransition(x, g.EventIndex(plant.EventName(e)), x)
    return g
