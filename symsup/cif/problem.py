"""A plain-automata problem written as a CIF model: the ``.gen`` form of a model and its CIF form side by side.

One global event declaration per event (``controllable`` / ``uncontrollable``), one ``plant`` automaton per
plant G_i and one ``requirement`` automaton per specification E_j, each with its whole alphabet declared (an
event of Σ_j without a transition is disabled everywhere), locations named after the automaton's states (turned
into CIF identifiers where they are not: ``2*`` → ``s2_``), the initial location and the marked ones flagged.
Loading the text gives the same supC(E, G) as the problem.
"""
from __future__ import annotations

import re

from symsup.cif.writer import KEYWORDS
from symsup.errors import InputError
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _identifiers(names: list[str]) -> list[str]:
    """Distinct CIF identifiers for ``names`` (valid ones kept; others prefixed ``s`` with ``_`` for each other
    character, then numbered apart)."""
    out: list[str] = []
    taken = {n for n in names if _IDENT.match(n) and n not in KEYWORDS}
    for n in names:
        if n in taken and n not in out:
            out.append(n)
            continue
        base = "s" + re.sub(r"[^A-Za-z0-9_]", "_", n)
        name, k = base, 1
        while name in taken or name in out:
            k += 1
            name = f"{base}_{k}"
        out.append(name)
    return out


def _automaton(kind: str, a: Automaton) -> str:
    locations = _identifiers(list(a.states))
    alphabet = ", ".join(e.name for e in a.events)
    lines = [f"{kind} {a.name}:", f"  alphabet {alphabet};" if a.events else "  alphabet;"]
    out: dict[int, list[str]] = {}
    for s, e, d in sorted(a.transitions):
        out.setdefault(s, []).append(f"    edge {a.events[e].name} goto {locations[d]};")
    for q, loc in enumerate(locations):
        lines.append(f"  location {loc}:")
        lines += ["    initial;"] * (q == a.initial) + ["    marked;"] * (q in a.marked) + out.get(q, [])
    return "\n".join(lines + ["end"])


def problem_cif(problem: Problem, comment: str | None = None) -> str:
    """The CIF text of ``problem`` (module docstring); ``comment`` goes first as ``//`` lines."""
    bad = [n for n in [e.name for e in problem.events] + [a.name for a in problem.plants + problem.specs]
           if not _IDENT.match(n) or n in KEYWORDS]
    if bad:
        raise InputError(f"not CIF identifiers: {', '.join(map(repr, bad))}")
    head = [f"// {ln}".rstrip() for ln in (comment or "").splitlines()]
    events: dict[bool, list[str]] = {True: [], False: []}
    for e in problem.events:
        events[e.controllable].append(e.name)
    decls = [f"{kind} {', '.join(names)};" for kind, names in (("controllable", events[True]),
                                                                 ("uncontrollable", events[False])) if names]
    blocks = ([_automaton("plant", a) for a in problem.plants]
              + [_automaton("requirement", a) for a in problem.specs])
    return "\n".join(head + decls) + "\n\n" + "\n\n".join(blocks) + "\n"
