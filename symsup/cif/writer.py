"""Writing the controlled system as CIF: the input text (imports re-pointed to the output location) plus a
``supervisor`` automaton with one guarded self loop per controllable event, as ESCET writes it, and an
initialisation predicate where the supervisor restricts initialisation. Written atomically."""
from __future__ import annotations

import os
import re
from pathlib import Path

from symsup.cif import ast
from symsup.model.efa import INFIX_TEXT, BoolT, Const, EnumT, Expr, Variable, VarRef
from symsup.cif.model import CifModel
from symsup.cif.parser import GRAMMAR
from symsup.errors import InputError
from symsup.io.atomic import write_text_atomic
from symsup.supervisor import Cube, Supervisor

KEYWORDS = frozenset(re.findall(r'"([a-z]+)"', GRAMMAR.read_text()))


_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def default_output(model_path: str | Path) -> Path:
    """ESCET's default output path: the input path less ``.cif``, plus ``.ctrlsys.cif``."""
    p = str(model_path)
    return Path((p[:-4] if p.endswith(".cif") else p) + ".ctrlsys.cif")


def check_sup_name(name: str) -> None:
    if not _IDENT.match(name) or name in KEYWORDS:
        raise InputError(f"--sup-name: {name!r} is not a valid CIF identifier")


def check_namespace(namespace: str) -> None:
    if not all(_IDENT.match(p) and p not in KEYWORDS for p in namespace.split(".")):
        raise InputError(f"--sup-namespace: {namespace!r} is not a dot-separated list of CIF identifiers")


def write_controlled(model: CifModel, supervisor: Supervisor, path: str | Path, sup_name: str | None = None,
                     namespace: str | None = None) -> str:
    """Write ``model`` with ``supervisor`` added to ``path`` (atomically: :mod:`symsup.io.atomic`); returns
    the name the supervisor automaton got. ``sup_name`` (default ``sup``) is renamed ``NAME2``, ``NAME3``, ...
    when it clashes with a top-level declaration (ESCET renames and warns); ``namespace`` (``a.b``) puts
    the whole result in groups ``a`` and ``b``."""
    path = Path(path)
    text = _relocated_text(model, path.resolve().parent)
    if sup_name is not None:
        check_sup_name(sup_name)
    if namespace:
        check_namespace(namespace)
    name = supervisor_name(model, sup_name or "sup")
    body = text.rstrip("\n") + "\n\n" + supervisor_automaton(model, supervisor, name) + "\n"
    out = body
    if namespace:  # the specification's annotations stay at the top
        parts = namespace.split(".")
        head, rest = body[:model.files[0].body_start], body[model.files[0].body_start:]
        out = (head + ("\n" if head else "") + "".join(f"group {_name(p)}:\n" for p in parts) + rest
               + "end\n" * len(parts))
    write_text_atomic(path, out, encoding="ascii")
    return name


def supervisor_name(model: CifModel, wanted: str = "sup") -> str:
    """``wanted``, or ``wanted2``, ``wanted3``, ... when a top-level declaration already has that name."""
    taken = {d.name for d in model.spec.decls if hasattr(d, "name")}
    name, k = wanted, 1
    while name in taken:
        k += 1
        name = f"{wanted}{k}"
    return name


def supervisor_automaton(model: CifModel, supervisor: Supervisor, name: str | None = None) -> str:
    """The CIF text of the supervisor automaton. The events a channel was split into (``c!sender?receiver``,
    one per sender edge and receiver, see :mod:`symsup.cif.resolve`) get one edge for ``c``, the union of
    their guards (a controllable channel splits only where no two pairs can communicate in one state)."""
    efa = model.efa
    name = name or supervisor_name(model)
    lines = [f"supervisor automaton {_name(name)}:"]
    if supervisor.initial_restricted():
        lines.append(f"  initial {_dnf(efa.variables, supervisor.initial_cubes())};")
    lines += ["  location:", "    initial;", "    marked;"]
    guards: dict[str, list[int]] = {}
    for e, (ev, controllable) in enumerate(efa.events):
        if controllable and efa.participants(e):
            guards.setdefault(ev.split("!")[0], []).append(e)
    for ev, events in guards.items():
        if len(events) == 1:
            text = _dnf(efa.variables, supervisor.guard_cubes(events[0]))
        else:  # a split channel: each pair's guard where that pair communicates (they never overlap)
            terms = []
            for e in events:
                g = _dnf(efa.variables, supervisor.guard_cubes(e))
                if g != "false":
                    cond = expression(efa.variables, model.channel_enabling[e])
                    terms.append(f"({cond})" if g == "true" else f"({cond}) and ({g})")
            text = " or ".join(f"({t})" for t in terms) if len(terms) > 1 else (terms[0] if terms else "false")
        lines.append(f"    edge {_name(ev)} when {text};")
    lines.append("end")
    return "\n".join(lines)


def _name(dotted: str) -> str:
    return ".".join(f"${p}" if p in KEYWORDS else p for p in dotted.split("."))


def merge_cubes(cubes: list[Cube]) -> list[Cube]:
    """Merge cubes that differ in the values of a single variable, until none do (keeps the same union)."""
    variables = sorted({v for c in cubes for v in c})
    full = [{v: c.get(v) for v in variables} for c in cubes]
    changed = True
    while changed and len(full) > 1:
        changed = False
        for v in variables:
            groups: dict[tuple, set] = {}
            for c in full:
                key = tuple((w, c[w]) for w in variables if w != v)
                vals = groups.setdefault(key, set())
                vals.add(c[v])
            if len(groups) < len(full):
                changed = True
                full = []
                for key, vals in groups.items():
                    c = dict(key)
                    c[v] = None if None in vals else frozenset().union(*vals)
                    full.append(c)
    return [{v: vals for v, vals in c.items() if vals is not None} for c in full]


def _dnf(variables: list[Variable], cubes: list[Cube]) -> str:
    if not cubes:
        return "false"
    cubes = merge_cubes(cubes)
    terms = []
    for cube in cubes:
        lits = [_literal(variables[v], vals) for v, vals in sorted(cube.items())
                if len(vals) < variables[v].size]
        terms.append(" and ".join(lits) if lits else "true")
    if "true" in terms:
        return "true"
    return " or ".join(f"({t})" if len(terms) > 1 and " " in t else t for t in terms)


def _literal(v: Variable, values: frozenset[int]) -> str:
    if not values:
        return "false"
    if isinstance(v.type, BoolT):
        return _name(v.name) if 1 in values else f"not {_name(v.name)}"
    if v.kind == "loc":
        assert isinstance(v.type, EnumT)  # a location variable
        locs = [f"{_name(v.name)}.{_name(v.type.literals[x])}" for x in sorted(values)]
        return locs[0] if len(locs) == 1 else "(" + " or ".join(locs) + ")"
    if isinstance(v.type, EnumT):
        scope = v.type.scope
        vals = [(f"{scope}." if scope else "") + v.type.literals[x] for x in sorted(values)]
        vals = [_name(x) for x in vals]
    else:
        vals = [str(x) for x in sorted(values)]
    eqs = [f"{_name(v.name)} = {x}" for x in vals]
    return eqs[0] if len(eqs) == 1 else "(" + " or ".join(eqs) + ")"


def _relocated_text(model: CifModel, out_dir: Path) -> str:
    """The top file's text with each of its import paths rewritten relative to ``out_dir``."""
    top = model.files[0]
    base = Path(top.file).resolve().parent
    imports: list[ast.Import] = []

    def walk(decls: tuple) -> None:
        for d in decls:
            if isinstance(d, ast.Import):
                imports.append(d)
            elif isinstance(d, ast.Group):
                walk(d.decls)

    walk(top.decls)
    text = top.text
    for imp in sorted(imports, key=lambda i: -i.token_start):
        target = os.path.relpath(base / imp.path, out_dir).replace(os.sep, "/")
        quoted = '"' + target.replace("\\", "\\\\").replace('"', '\\"') + '"'
        text = text[:imp.token_start] + quoted + text[imp.token_end:]
    return text


def expression(variables: list[Variable], e: Expr) -> str:
    """The CIF text of an IR expression (absolute names; fully parenthesised)."""
    if isinstance(e, Const):
        if isinstance(e.type, BoolT):
            return "true" if e.value else "false"
        if isinstance(e.type, EnumT):
            scope = e.type.scope
            return _name((f"{scope}." if scope else "") + e.type.literals[e.as_int()])
        return str(e.value)
    if isinstance(e, VarRef):
        return _name(variables[e.var].name)
    if e.op == "eq" and isinstance(e.args[0], VarRef) and variables[e.args[0].var].kind == "loc" \
            and isinstance(e.args[1], Const):
        v = variables[e.args[0].var]
        assert isinstance(v.type, EnumT)  # a location variable
        return f"{_name(v.name)}.{_name(v.type.literals[e.args[1].as_int()])}"
    args = [expression(variables, a) for a in e.args]
    if e.op in INFIX_TEXT:
        return f"({args[0]} {INFIX_TEXT[e.op]} {args[1]})"
    if e.op == "not":
        return f"(not {args[0]})"
    if e.op == "neg":
        return f"(-{args[0]})"
    if e.op == "ite":
        return f"(if {args[0]}: {args[1]} else {args[2]} end)"
    return f"{e.op}({', '.join(args)})"  # min, max, abs
