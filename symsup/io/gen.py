"""libFAUDES ``.gen`` files: the token format (``Write``) and the XML format (``XWrite``), read and written.

Token format: ``<Generator> "name"`` or ``<Generator name="M1" ftype="System">`` holding the sections
``<Alphabet> <States> <TransRel> <InitStates> <MarkedStates>``; ``%`` starts a comment; names are quoted or bare;
``+C+`` after an event marks it controllable (other flags such as ``+O+`` are accepted; ``+o+``, libFAUDES'
unobservable, is read by :func:`read_unobservable`, not by :func:`read_gen`); a state is a
name, a name with an explicit index (``s1#3``), a bare index (an unnamed state), or an index range
``<Consecutive> 1 20 </Consecutive>``.  XML format: ``<Alphabet><Event name=..><Controllable/></Event>``,
``<StateSet><State id=.. name=..><Initial/><Marked/></State>``, ``<TransitionRelation><Transition x1 event x2/>``.

Observability (libFAUDES' ``AttributeCFlags``): an event is observable unless its flags clear it — in the token
format the letters of its ``+…+`` flags are applied in order, ``O`` sets and ``o`` clears (libFAUDES writes an
unobservable event as ``+o+``, a controllable unobservable one as ``+Co+``); in the XML format
``<Observable value="false"/>`` clears it, ``<Observable/>`` sets it.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Iterator, Mapping, Sequence
from xml.parsers import expat

from symsup.errors import InputError
from symsup.io.atomic import write_text_atomic
from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem

_TOKEN = re.compile(r'''
    (?P<ws>[ \t\r\f\v]+) | (?P<nl>\n) | (?P<comment>%[^\n]*)
  | (?P<tag></?[A-Za-z_][\w.-]*(?:\s+[A-Za-z_][\w.-]*\s*=\s*"[^"]*")*\s*/?>)
  | (?P<string>"[^"\n]*")
  | (?P<option>\+[A-Za-z]*\+)
  | (?P<word>[^\s"<>%]+)
''', re.VERBOSE)
_TAG = re.compile(r'<(/?)([A-Za-z_][\w.-]*)((?:\s+[A-Za-z_][\w.-]*\s*=\s*"[^"]*")*)\s*(/?)>')
_ATTR = re.compile(r'([A-Za-z_][\w.-]*)\s*=\s*"([^"]*)"')


@dataclass
class _Tok:
    kind: str      # begin, end, empty, string, option, word
    value: str
    line: int
    attrs: dict[str, str] | None = None


def _tokens(text: str, file: str) -> Iterator[_Tok]:
    line, pos = 1, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise InputError(f"unexpected character {text[pos]!r}", file, line)
        pos = m.end()
        kind = m.lastgroup
        if kind == "nl":
            line += 1
        elif kind == "tag":
            t = _TAG.match(m.group())
            assert t is not None
            attrs = dict(_ATTR.findall(t.group(3)))
            k = "end" if t.group(1) else ("empty" if t.group(4) else "begin")
            yield _Tok(k, t.group(2), line, attrs)
        elif kind == "string":
            yield _Tok("string", m.group()[1:-1], line)
        elif kind in ("option", "word"):
            yield _Tok(kind, m.group(), line)


class _StateTable:
    """libFAUDES state identities: an index per state, names optional (an unnamed state is named by index)."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.by_index: dict[int, str] = {}
        self.by_name: dict[str, int] = {}

    def declare(self, name: str | None, index: int | None, line: int) -> None:
        if index is None:
            index = max(self.by_index, default=0) + 1
        if index in self.by_index:
            raise InputError(f"state index {index} declared twice", self.file, line)
        if name is not None and name in self.by_name:
            raise InputError(f"state {name!r} declared twice", self.file, line)
        label = name if name is not None else str(index)
        self.by_index[index] = label
        self.by_name[label] = index

    def resolve(self, tok: _Tok) -> int:
        if tok.kind == "word" and tok.value.isdigit():
            idx = int(tok.value)
            if idx not in self.by_index:
                raise InputError(f"undeclared state index {idx}", self.file, tok.line)
            return idx
        if tok.value not in self.by_name:
            raise InputError(f"undeclared state {tok.value!r}", self.file, tok.line)
        return self.by_name[tok.value]


def _split_index(tok: _Tok, file: str) -> tuple[str | None, int | None]:
    """``name``, ``name#idx`` or a bare ``idx`` (unnamed state)."""
    v = tok.value
    if tok.kind == "word" and v.isdigit():
        return None, int(v)
    if "#" in v:  # libFAUDES writes "name#idx" both bare and quoted
        name, _, idx = v.rpartition("#")
        if not idx.isdigit() or not name:
            raise InputError(f"bad state token {v!r}", file, tok.line)
        return name, int(idx)
    return v, None


def _parse_tokens(text: str, file: str) -> tuple[str, list[tuple[str, bool | None, int]], _StateTable,
                                                  list[tuple[_Tok, _Tok, _Tok]], list[_Tok], list[_Tok], bool]:
    toks = list(_tokens(text, file))
    pos = 0

    def peek() -> _Tok | None:
        return toks[pos] if pos < len(toks) else None

    def take() -> _Tok:
        nonlocal pos
        if pos >= len(toks):
            raise InputError("unexpected end of file", file, text.count("\n") + 1)
        pos += 1
        return toks[pos - 1]

    first = take()
    if first.kind != "begin" or first.value != "Generator":
        raise InputError(f"expected <Generator>, found {first.value!r}", file, first.line)
    attrs = first.attrs or {}
    name = attrs.get("name", "Generator")
    typed = attrs.get("ftype") == "System"
    nxt = peek()
    if nxt is not None and nxt.kind in ("string", "word"):
        name = take().value
    events: list[tuple[str, bool | None, int]] = []
    states = _StateTable(file)
    trans: list[tuple[_Tok, _Tok, _Tok]] = []
    init: list[_Tok] = []
    marked: list[_Tok] = []

    def items(section: str) -> Iterator[_Tok]:
        """Tokens of a section up to its end tag; ``<Consecutive> a b`` ranges expand to word tokens."""
        while True:
            t = take()
            if t.kind == "end":
                if t.value != section:
                    raise InputError(f"expected </{section}>, found </{t.value}>", file, t.line)
                return
            if t.kind == "begin" and t.value == "Consecutive":
                a, b, e = take(), take(), take()
                if not (a.value.isdigit() and b.value.isdigit()) or e.kind != "end":
                    raise InputError("malformed <Consecutive> range", file, a.line)
                for i in range(int(a.value), int(b.value) + 1):
                    yield _Tok("word", str(i), a.line)
                continue
            if t.kind in ("begin", "empty"):  # (an end tag has returned above)
                raise InputError(f"unexpected <{t.value}> in <{section}>", file, t.line)
            yield t

    while True:
        t = take()
        if t.kind == "end":
            if t.value != "Generator":
                raise InputError(f"expected </Generator>, found </{t.value}>", file, t.line)
            break
        if t.kind == "empty":
            continue
        if t.kind != "begin":
            raise InputError(f"unexpected token {t.value!r}", file, t.line)
        sec = t.value
        if sec == "Alphabet":
            for it in items(sec):
                if it.kind == "option":
                    if not events:
                        raise InputError(f"flag {it.value} before any event", file, it.line)
                    if "C" in it.value or "c" in it.value:  # +C+ controllable, +c+ uncontrollable
                        n, _, ln = events[-1]
                        events[-1] = (n, "C" in it.value, ln)
                        typed = True
                else:
                    events.append((it.value, None, it.line))
        elif sec == "States":
            for it in items(sec):
                if it.kind != "option":
                    nm, idx = _split_index(it, file)
                    states.declare(nm, idx, it.line)
        elif sec == "TransRel":
            row: list[_Tok] = []
            for it in items(sec):
                if it.kind == "option":
                    continue
                row.append(it)
                if len(row) == 3:
                    trans.append((row[0], row[1], row[2]))
                    row = []
            if row:
                raise InputError("incomplete transition (expected source, event, target)", file, row[0].line)
        elif sec in ("InitStates", "MarkedStates"):
            (init if sec == "InitStates" else marked).extend(i for i in items(sec) if i.kind != "option")
        else:  # an attribute section of another generator type: skip it, balanced
            depth = 1
            while depth:
                u = take()
                depth += {"begin": 1, "end": -1}.get(u.kind, 0)
    if pos < len(toks):
        raise InputError(f"unexpected content after </Generator>: {toks[pos].value!r}", file, toks[pos].line)
    return name, events, states, trans, init, marked, typed


def _build(name: str, events: list[tuple[str, bool | None, int]], states: _StateTable,
           trans: list[tuple[int, str, int, int]], init: list[tuple[int, int]], marked: list[int],
           typed: bool, file: str, controllability: Mapping[str, bool] | None) -> Automaton:
    ev_names = [e[0] for e in events]
    for n, _, ln in events:
        if ev_names.count(n) > 1:
            raise InputError(f"event {n!r} declared twice", file, ln)
    if not typed and controllability is not None:
        evs = tuple(Event(n, bool(controllability.get(n))) for n, _, _ in events)
    else:
        evs = tuple(Event(n, bool(c)) for n, c, _ in events)
    ev_index = {e.name: i for i, e in enumerate(evs)}
    order = sorted(states.by_index)
    pos = {idx: i for i, idx in enumerate(order)}
    if not init:
        raise InputError("no initial state", file)
    if len(init) > 1:
        raise InputError("more than one initial state (only deterministic automata are supported)", file,
                         init[1][1])
    triples = []
    seen: dict[tuple[int, int], tuple[int, int]] = {}
    for s, ev, d, ln in trans:
        if ev not in ev_index:
            raise InputError(f"transition on undeclared event {ev!r}", file, ln)
        key = (pos[s], ev_index[ev])
        if key in seen and seen[key][0] != pos[d]:
            raise InputError(f"nondeterministic: state {states.by_index[s]!r} has two {ev!r} transitions "
                             f"(the first on line {seen[key][1]})", file, ln)
        if key not in seen:
            seen[key] = (pos[d], ln)
            triples.append((pos[s], ev_index[ev], pos[d]))
    return Automaton(name, evs, tuple(states.by_index[i] for i in order), pos[init[0][0]],
                     frozenset(pos[m] for m in marked), tuple(triples))


def parse_gen(text: str, file: str = "<string>",
              controllability: Mapping[str, bool] | None = None) -> Automaton:
    """Parse libFAUDES generator text (token or XML format).

    Events carry ``+C+`` flags in System files; for a plain Generator (no flags at all), controllability is
    taken from ``controllability`` when given (e.g. the plants' events), else every event is uncontrollable.
    """
    stripped = text.lstrip()
    if stripped.startswith("<?xml"):  # white space before the declaration, which expat refuses, is skipped
        return _parse_xml(stripped, file, controllability, text[:len(text) - len(stripped)].count("\n"))
    if re.search(r"<StateSet\b|<TransitionRelation\b", text):
        return _parse_xml(text, file, controllability)
    name, events, states, trans, init, marked, typed = _parse_tokens(text, file)
    t = [(states.resolve(a), b.value, states.resolve(c), a.line) for a, b, c in trans]
    return _build(name, events, states, t, [(states.resolve(i), i.line) for i in init],
                  [states.resolve(m) for m in marked], typed, file, controllability)


def _parse_xml(text: str, file: str, controllability: Mapping[str, bool] | None, skipped_lines: int = 0) -> Automaton:
    """libFAUDES' XML format; ``skipped_lines``: lines cut off before ``text`` (added to every line reported)."""
    parser = expat.ParserCreate("UTF-8")  # the text is already decoded; override the declared encoding

    def line() -> int:
        return parser.CurrentLineNumber + skipped_lines
    stack: list[str] = []
    name = "Generator"
    typed = False
    events: list[tuple[str, bool | None, int]] = []
    states = _StateTable(file)
    trans: list[tuple[int, str, int, int]] = []
    init: list[tuple[int, int]] = []
    marked: list[int] = []
    current_state: list[int] = []

    def need(attrs: dict, key: str, tag: str) -> str:
        if key not in attrs:
            raise InputError(f"<{tag}> without {key}=", file, line())
        return attrs[key]

    def index(v: str) -> int:
        if not v.isdigit():
            raise InputError(f"bad state id {v!r}", file, line())
        return int(v)

    def start(tag: str, attrs: dict) -> None:
        nonlocal name, typed
        parent = stack[-1] if stack else None
        stack.append(tag)
        ln = line()
        if parent is None and tag != "Generator":
            raise InputError(f"expected <Generator>, found <{tag}>", file, ln)
        if tag == "Generator" and parent is None:
            name = attrs.get("name", name)
            typed = attrs.get("ftype") == "System"
        elif tag == "Event" and parent == "Alphabet":
            events.append((need(attrs, "name", tag), None, ln))
        elif tag == "Controllable" and parent == "Event":
            n, _, l0 = events[-1]
            events[-1] = (n, True, l0)
            typed = True
        elif tag == "State" and parent in ("StateSet", "States"):
            idx = index(need(attrs, "id", tag))
            states.declare(attrs.get("name"), idx, ln)
            current_state[:] = [idx]
        elif tag in ("Initial", "Marked") and parent == "State":
            (init.append((current_state[0], ln)) if tag == "Initial" else marked.append(current_state[0]))
        elif tag == "Transition":
            x1, x2 = index(need(attrs, "x1", tag)), index(need(attrs, "x2", tag))
            for x in (x1, x2):
                if x not in states.by_index:
                    raise InputError(f"transition on undeclared state id {x}", file, ln)
            trans.append((x1, need(attrs, "event", tag), x2, ln))

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    try:
        parser.Parse(text.encode("utf-8"), True)
    except expat.ExpatError as exc:
        raise InputError(f"malformed XML: {expat.errors.messages[exc.code]}", file, exc.lineno + skipped_lines,
                         exc.offset + 1) from None
    return _build(name, events, states, trans, init, marked, typed, file, controllability)


def read_gen(path: str | os.PathLike, controllability: Mapping[str, bool] | None = None) -> Automaton:
    """Read a ``.gen`` file (token or XML format); errors name the file and line."""
    return parse_gen(_read_text(path), str(path), controllability)


def _read_text(path: str | os.PathLike) -> str:
    """The file's text (UTF-8, else Latin-1); a file that cannot be read is an :class:`InputError`."""
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", str(path)) from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


_VALID_SYMBOL = re.compile(r'^[^\s"<>%#+]+$')


def _is_symbol(name: str) -> bool:
    """Names libFAUDES accepts (quoted): non-empty, without blanks, quotes, markup or index characters."""
    return bool(_VALID_SYMBOL.match(name))


def format_gen(a: Automaton) -> str:
    """The token format libFAUDES ``Write`` produces, for a System (``+C+`` on controllable events)."""
    for e in a.events:
        if not _is_symbol(e.name):
            raise InputError(f"event name {e.name!r} cannot be written to a .gen file")
    labels = [f'"{s}"' if _is_symbol(s) else str(i + 1) for i, s in enumerate(a.states)]
    lines = [f'<Generator name="{a.name}" ftype="System">', "", "<Alphabet>"]
    lines += [f'"{e.name}"' + (" +C+" if e.controllable else "") for e in a.events]
    lines += ["</Alphabet>", "", "<States>"]
    lines += labels
    lines += ["</States>", "", "<TransRel>"]
    lines += [f'{labels[s]} "{a.events[e].name}" {labels[d]}' for s, e, d in sorted(a.transitions)]
    lines += ["</TransRel>", "", "<InitStates>", labels[a.initial], "</InitStates>", "", "<MarkedStates>"]
    lines += [labels[q] for q in sorted(a.marked)]
    lines += ["</MarkedStates>", "", "</Generator>", ""]
    return "\n".join(lines)


def write_gen(a: Automaton, path: str | os.PathLike) -> None:
    """Write ``a`` as a libFAUDES System file, atomically."""
    write_text_atomic(path, format_gen(a))


def read_problem(plants: Sequence[str], specs: Sequence[str]) -> Problem:
    """Read plant and specification ``.gen`` files; plain-Generator specs take the plants' Σc."""
    plant_automata = [read_gen(p) for p in plants]
    flags = {e.name: e.controllable for a in plant_automata for e in a.events}
    spec_automata = [read_gen(s, controllability=flags) for s in specs]
    try:
        return Problem(plant_automata, spec_automata)
    except InputError as exc:
        raise exc.located(", ".join(list(plants) + list(specs))) from None


class _AlphabetDone(Exception):
    """Raised by the XML handlers at ``</Alphabet>``: the rest of the file is not needed."""


def gen_unobservable(text: str, file: str = "<string>") -> frozenset[str]:
    """The events that generator text declares unobservable (libFAUDES ``+o+`` flags, ``<Observable
    value="false"/>``; see the module docstring); only the ``<Alphabet>`` section is read."""
    observable: dict[str, bool] = {}
    stripped = text.lstrip()
    if stripped.startswith("<?xml") or re.search(r"<StateSet\b|<TransitionRelation\b", text):
        parser = expat.ParserCreate("UTF-8")
        stack: list[str] = []
        current: list[str] = []

        def start(tag: str, attrs: dict) -> None:
            parent = stack[-1] if stack else None
            stack.append(tag)
            if tag == "Event" and parent == "Alphabet" and "name" in attrs:
                current[:] = [attrs["name"]]
                observable.setdefault(attrs["name"], True)
            elif tag == "Observable" and parent == "Event" and current:
                observable[current[0]] = attrs.get("value", "true").strip().lower() != "false"

        def end(tag: str) -> None:
            stack.pop()
            if tag == "Alphabet":
                raise _AlphabetDone
        parser.StartElementHandler = start
        parser.EndElementHandler = end
        try:
            parser.Parse(stripped.encode("utf-8"), True)
        except _AlphabetDone:
            pass
        except expat.ExpatError as exc:
            raise InputError(f"malformed XML: {expat.errors.messages[exc.code]}", file, exc.lineno) from None
    else:
        inside = False
        last: str | None = None
        for tok in _tokens(text, file):
            if tok.kind == "begin" and tok.value == "Alphabet":
                inside = True
            elif tok.kind == "end" and tok.value == "Alphabet":
                break
            elif inside and tok.kind == "option" and last is not None:
                for ch in tok.value.strip("+"):
                    if ch in "Oo":
                        observable[last] = ch == "O"
            elif inside and tok.kind in ("string", "word"):
                last = tok.value
                observable.setdefault(last, True)
    return frozenset(n for n, o in observable.items() if not o)


def read_unobservable(path: str | os.PathLike) -> frozenset[str]:
    """The events a ``.gen`` file declares unobservable (:func:`gen_unobservable`); errors name the file."""
    return gen_unobservable(_read_text(path), str(path))
