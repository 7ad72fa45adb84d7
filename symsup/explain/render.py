"""Answers as text (event names and every component's state along the run) and as Graphviz drawings.

The drawing puts each component in its own cluster and marks the run through it: the visited states are
filled, the transitions taken are bold and labelled with their step numbers, so a counterexample can be
followed automaton by automaton.  Components with more than ``max_states`` states show only the visited ones.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from symsup.explain.result import Explanation, MinimalResult, Trace
from symsup.model.automaton import Event
from symsup.model.problem import Problem


class HasEvents(Protocol):
    """What the text renderers read: a :class:`Problem`, or anything with ``events`` (the CIF system)."""

    @property
    def events(self) -> Sequence[Event]: ...


def trace_text(trace: Trace, controllable: dict[str, bool], mark: dict[int, str] | None = None) -> list[str]:
    """One line per state (``[k] C1=q1 C2=q2 …``) and one per event (``--σ (c|u)-->``, plus ``mark`` notes)."""
    lines = []
    for k, names in enumerate(trace.states):
        lines.append(f"  [{k}] " + "  ".join(f"{c}={q}" for c, q in names))
        if k < len(trace.events):
            ev = trace.events[k]
            note = (mark or {}).get(k + 1, "")
            kind = "controllable" if controllable.get(ev, True) else "uncontrollable"
            lines.append(f"      --{ev}--> ({kind}{', ' + note if note else ''})")
    return lines


def violation_line(v: dict) -> str:
    if v["event"] is None:  # CIF: a requirement state invariant
        return f"  then: the requirement invariant {' and '.join(v['specifications'])} does not hold"
    return (f"  then: {v['event']} (uncontrollable) is possible in the plant but forbidden by "
            f"{', '.join(v['specifications'])}")


def explanation_text(ex: Explanation, problem: HasEvents) -> str:
    """``problem``: a :class:`Problem`, or anything with ``events`` (each with ``name`` and ``controllable``)."""
    flags = {e.name: e.controllable for e in problem.events}
    out = [f"{ex.kind}: {ex.summary}"]
    if ex.trace is not None and ex.trace.events:
        notes = {}
        if ex.uncontrollable_from:
            notes[ex.uncontrollable_from] = "disabled by Ψ"
        if ex.loop_from is not None:
            notes[ex.loop_from + 1] = "cycle starts"
        out.append("run:")
        out += trace_text(ex.trace, flags, notes)
    elif ex.trace is not None:
        out.append("state:")
        out += trace_text(ex.trace, flags)
    if ex.violation:
        out.append(violation_line(ex.violation))
    return "\n".join(out) + "\n"


def minimal_text(res: MinimalResult, problem: HasEvents) -> str:
    flags = {e.name: e.controllable for e in problem.events}
    if res.admitted:
        return f"minimal behaviour admitted: {res.reason}\n"
    word = " ".join(res.counterexample) if res.counterexample else "ε"
    out = [f"minimal behaviour NOT admitted; shortest counterexample: {word}", f"reason ({res.reason_kind}): "
           f"{res.reason}"]
    if res.trace is not None:
        n = len(res.counterexample or ())
        out.append("run:")
        out += trace_text(res.trace, flags, {n: "disabled by Ψ"} if res.reason_kind == "disabled" else None)
    if res.explanation is not None and res.explanation.violation:
        out.append(violation_line(res.explanation.violation))
    return "\n".join(out) + "\n"


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def run_dot(trace: Trace, controllable: dict[str, bool], name: str = "run") -> str:
    """DOT of the run alone, one node per step listing the state (for CIF models, whose components are not
    automata over names): changed entries first and in bold; uncontrollable steps dashed."""
    out = [f"digraph {_q(name)} {{", "  rankdir=TB;", '  node [shape=box, fontname="Helvetica"];',
           '  edge [fontname="Helvetica"];']
    prev: dict[str, str] = {}
    for k, names in enumerate(trace.states):
        cur = dict(names)
        changed = [f"<B>{_h(c)}={_h(v)}</B>" for c, v in names if k and prev.get(c) != v]
        rest = [f"{_h(c)}={_h(v)}" for c, v in names if not (k and prev.get(c) != v)]
        out.append(f"  s{k} [label=<[{k}]<BR/>{'<BR/>'.join(changed + rest)}>];")
        prev = cur
    for k, ev in enumerate(trace.events):
        style = "solid" if controllable.get(ev, True) else "dashed"
        out.append(f"  s{k} -> s{k + 1} [label={_q(f'{ev} #{k + 1}')}, style={style}];")
    out.append("}")
    return "\n".join(out) + "\n"


def _h(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def trace_dot(trace: Trace, problem: Problem, name: str = "run", max_states: int = 40) -> str:
    """DOT: every component as a cluster, the run's states filled and its transitions bold with step numbers."""
    out = [f"digraph {_q(name)} {{", "  rankdir=LR;", '  node [shape=circle, fontname="Helvetica"];',
           '  edge [fontname="Helvetica"];']
    for c, a in enumerate(problem.components):
        visited = [dict(s)[a.name] for s in trace.states]
        taken: dict[tuple[str, str, str], list[int]] = {}
        for k, ev in enumerate(trace.events):
            if ev in a.event_index:
                taken.setdefault((visited[k], ev, visited[k + 1]), []).append(k + 1)
        shown = set(a.states) if a.num_states <= max_states else set(visited)
        kind = "plant" if c < len(problem.plants) else "specification"
        out.append(f"  subgraph cluster_{c} {{")
        out.append(f"    label={_q(f'{a.name} ({kind})')};")
        for q, s in enumerate(a.states):
            if s not in shown:
                continue
            attrs = [f"label={_q(s)}", f"shape={'doublecircle' if q in a.marked else 'circle'}"]
            if s in visited:
                attrs.append('style=filled, fillcolor="#ffd27f"')
            out.append(f"    c{c}_{q} [{', '.join(attrs)}];")
        out.append(f'    c{c}_init [shape=point, width=0.05, label=""];')
        out.append(f"    c{c}_init -> c{c}_{a.initial};")
        for si, e, di in a.transitions:
            src, event, dst = a.states[si], a.events[e], a.states[di]
            if src not in shown or dst not in shown:
                continue
            steps = taken.get((src, event.name, dst))
            style = "solid" if event.controllable else "dashed"
            if steps:
                label = f"{event.name} #{','.join(map(str, steps))}"
                out.append(f"    c{c}_{si} -> c{c}_{di} [label={_q(label)}, style={style}, penwidth=2.5, "
                           f"color=red, fontcolor=red];")
            else:
                out.append(f"    c{c}_{si} -> c{c}_{di} [label={_q(event.name)}, style={style}, color=gray];")
        out.append("  }")
    out.append("}")
    return "\n".join(out) + "\n"
