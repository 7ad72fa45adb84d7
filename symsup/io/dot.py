"""Graphviz DOT drawings of automata and supervisors.

Marked states are double circles, the initial state has an arrow from nowhere, uncontrollable events are drawn
dashed (controllable solid).  For a supervisor, every event that Ψ disables at a state is a red dotted stub.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.supervisor import Supervisor


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def automaton_to_dot(a: Automaton, disabled: dict[int, list[str]] | None = None) -> str:
    """DOT text for ``a``; ``disabled`` maps a state index to the events Ψ disables there."""
    out = [f"digraph {_q(a.name)} {{", "  rankdir=LR;", '  node [shape=circle, fontname="Helvetica"];',
           '  edge [fontname="Helvetica"];', '  __init [shape=point, width=0.05, label=""];']
    for q, name in enumerate(a.states):
        shape = "doublecircle" if q in a.marked else "circle"
        out.append(f"  s{q} [label={_q(name)}, shape={shape}];")
    out.append(f"  __init -> s{a.initial};")
    for s, e, d in a.transitions:
        ev = a.events[e]
        style = "solid" if ev.controllable else "dashed"
        out.append(f"  s{s} -> s{d} [label={_q(ev.name)}, style={style}];")
    for q, events in (disabled or {}).items():
        for k, name in enumerate(events):
            out.append(f'  off{q}_{k} [shape=point, width=0.04, color=red, label=""];')
            out.append(f"  s{q} -> off{q}_{k} [label={_q(name)}, color=red, fontcolor=red, style=dotted];")
    out.append("}")
    return "\n".join(out) + "\n"


def supervisor_to_dot(sup: Supervisor, name: str = "S") -> str:
    """DOT text for S with Ψ's disablements drawn as red dotted stubs."""
    a = sup.to_automaton(name)
    rows = sup.state_tuples().tolist()
    disabled = {x: events for x, row in enumerate(rows) if (events := sup.disabled_events(row))}
    return automaton_to_dot(a, disabled)
