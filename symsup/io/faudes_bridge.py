"""Conversion to and from libFAUDES (PyPI ``faudes``), the trusted peer of the differential tests and
benchmarks.  ``faudes`` is an optional (test/benchmark) dependency, imported on first use."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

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
    for event in a.events:
        (g.InsControllableEvent if event.controllable else g.InsUncontrollableEvent)(event.name)
        ev.append(g.EventIndex(event.name))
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


def compose(automata):
    """The synchronous product (``faudes.Parallel``) of ``faudes`` systems, folded left to right."""
    faudes = _faudes()
    g = automata[0]
    for h in automata[1:]:
        out = faudes.System()
        faudes.Parallel(g, h, out)
        g = out
    return g


def supcon_inputs(plants: Sequence, specs: Sequence):
    """(G, E') for ``faudes.SupCon`` from ``faudes`` systems: G = ‖ plants, E' = ‖ specs lifted to Σ_G
    (``InvProject``, since SupCon wants equal alphabets; Σ* when there is no specification)."""
    faudes = _faudes()
    plant = compose(list(plants))
    spec = compose(list(specs)) if specs else _full(plant)
    faudes.InvProject(spec, plant.Alphabet())
    return plant, spec


def supcon(plants: Sequence[Automaton], specs: Sequence[Automaton]):
    """libFAUDES' supC ``SupCon(G, E')`` of a problem's components; returns the ``faudes.System`` result."""
    faudes = _faudes()
    plant, spec = supcon_inputs([to_faudes(p) for p in plants], [to_faudes(s) for s in specs])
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


def trim_plant(problem):
    """``problem`` with its plant replaced by the trim of G = G1 ‖ … ‖ Gn (``faudes.Trim``), and the
    specifications whose events the trim plant still has. libFAUDES' ``SupConNorm`` takes the plant's language
    as the closure of Lm(G), which is L(G) only for a trim plant."""
    from symsup.model.problem import Problem  # noqa: PLC0415
    faudes = _faudes()
    g = compose([to_faudes(p) for p in problem.plants])
    faudes.Trim(g)
    if g.Size() == 0:
        return problem
    plant = from_faudes(g, {e.name: e.controllable for e in problem.events})
    return Problem([plant], [s for s in problem.specs if {e.name for e in s.events} <= set(plant.event_names)])


def supconnorm(problem, unobservable):
    """libFAUDES' ``SupConNorm(G, Σc, Σo, G ‖ E)`` of a problem (the specification taken with G, since
    SupConNorm marks by its specification only); returns the ``faudes.Generator`` result."""
    faudes = _faudes()
    plant, spec = supcon_inputs([to_faudes(a) for a in problem.plants], [to_faudes(a) for a in problem.specs])
    both = faudes.Generator()
    faudes.Parallel(plant, spec, both)
    hidden = set(unobservable)
    ctrl, obs = faudes.EventSet(), faudes.EventSet()
    for e in problem.events:
        if e.controllable:
            ctrl.Insert(e.name)
        if e.name not in hidden:
            obs.Insert(e.name)
    result = faudes.Generator()
    faudes.SupConNorm(plant, ctrl, obs, both, result)
    return result
