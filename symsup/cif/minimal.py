"""Minimal behaviour A written in a CIF model: top-level automata named ``minimal_*`` (or named on the command
line), taken out of the specification before resolution and read as plain automata over the model's events
(locations, ``initial;``/``marked;``, edges with events and ``goto``; no guards, updates or declarations).
Without them the model is the same as for ``symsup synth``, which loads every CIF file through
:func:`load_model`.
"""
from __future__ import annotations

from pathlib import Path
from collections.abc import Sequence

from symsup.cif import ast
from symsup.cif.model import CifModel, load
from symsup.errors import InputError
from symsup.model.automaton import Automaton

MINIMAL_PREFIX = "minimal_"


def load_model(path: str | Path, minimal_names: Sequence[str] | None = None
               ) -> tuple[CifModel, list[Automaton]]:
    """The model without its minimal-behaviour automata, and the automata of A (see the module docstring).

    Every top-level automaton named ``minimal_*`` and every one in ``minimal_names`` is taken out; A is made of
    those in ``minimal_names``, or (None or empty) of the ``minimal_*`` ones."""
    names = set(minimal_names or ())
    chosen: list[ast.Automaton] = []

    def take_out(spec: ast.Specification) -> ast.Specification:
        top = {d.name: d for d in spec.decls if isinstance(d, ast.Automaton) and d.params is None}
        missing = sorted(names - set(top))
        if missing:
            raise InputError(f"--minimal: no top-level automaton named {', '.join(missing)} in the model", str(path))
        chosen.extend(d for d in top.values() if (d.name in names if names else d.name.startswith(MINIMAL_PREFIX)))
        removed = {id(d) for d in top.values() if d.name in names or d.name.startswith(MINIMAL_PREFIX)}
        return ast.Specification(spec.file, spec.text, tuple(d for d in spec.decls if id(d) not in removed))

    model = load(path, take_out)
    flags = dict(model.efa.events)
    return model, [plain_automaton(a, flags) for a in chosen]


def plain_automaton(a: ast.Automaton, flags: dict[str, bool]) -> Automaton:
    """A CIF automaton without data as an :class:`Automaton` over the model's (absolute) event names."""
    def err(msg: str, pos: ast.Pos) -> InputError:
        return InputError(f"minimal automaton {a.name!r}: {msg}", pos.file, pos.line, pos.column)
    if a.decls:
        raise err("only locations and edges are allowed (no declarations)", a.pos)
    names = [loc.name or "*" for loc in a.locations]
    initial = [loc for loc in a.locations if loc.initial is not None]
    if len(initial) != 1 or initial[0].initial:
        raise err("needs exactly one location with a plain 'initial;'", a.pos)
    trans, used = [], {}
    for loc in a.locations:
        if loc.marked:
            raise err("'marked' with a predicate is not supported", loc.pos)
        if loc.invariants:
            raise err("invariants are not supported", loc.pos)
        for edge in loc.edges:
            if edge.guards or edge.updates:
                raise err("guards and updates are not supported", edge.pos)
            target = edge.target or loc.name or "*"
            if target not in names:
                raise err(f"unknown location {target!r}", edge.pos)
            for ref in edge.events:
                name = ref.name.lstrip(".")
                if name not in flags:
                    raise err(f"unknown event {ref.name!r} (give the absolute name of an event of the model)",
                              ref.pos)
                used[name] = flags[name]
                trans.append((loc.name or "*", name, target))
    try:
        return Automaton.build(a.name, used, trans, initial[0].name or "*",
                               [loc.name or "*" for loc in a.locations if loc.marked is not None], names)
    except InputError as exc:
        raise exc.located(a.pos.file) from None
