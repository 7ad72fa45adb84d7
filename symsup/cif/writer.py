"""Writing the controlled system as CIF: the input text (imports re-pointed to the output location) plus a
``supervisor`` automaton with one guarded self loop per controllable event, as ESCET writes it, and an
initialisation predicate where the supervisor restricts initialisation. Written atomically."""
from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

from symsup.cif import ast
from symsup.model.efa import BoolT, EnumT, Variable
from symsup.cif.model import CifModel
from symsup.cif.parser import GRAMMAR
from symsup.supervisor import Cube, Supervisor

_KEYWORDS = frozenset(re.findall(r'"([a-z]+)"', GRAMMAR.read_text()))


def write_controlled(model: CifModel, supervisor: Supervisor, path: str | Path) -> None:
    """Write ``model`` with ``supervisor`` added to ``path`` (temp file, then ``os.replace``)."""
    path = Path(path)
    text = _relocated_text(model, path.resolve().parent)
    out = text.rstrip("\n") + "\n\n" + supervisor_automaton(model, supervisor) + "\n"
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=str(path.parent) or ".")
    try:
        with os.fdopen(fd, "w", encoding="ascii") as f:
            f.write(out)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def supervisor_automaton(model: CifModel, supervisor: Supervisor) -> str:
    """The CIF text of the supervisor automaton."""
    efa = model.efa
    taken = {d.name for d in model.spec.decls if hasattr(d, "name")}
    name, k = "sup", 1
    while name in taken:
        k += 1
        name = f"sup{k}"
    lines = [f"supervisor automaton {name}:"]
    if supervisor.initial_restricted():
        lines.append(f"  initial {_dnf(efa.variables, supervisor.initial_cubes())};")
    lines += ["  location:", "    initial;", "    marked;"]
    for e, (ev, controllable) in enumerate(efa.events):
        if controllable and efa.participants(e):
            lines.append(f"    edge {_name(ev)} when {_dnf(efa.variables, supervisor.guard_cubes(e))};")
    lines.append("end")
    return "\n".join(lines)


def _name(dotted: str) -> str:
    return ".".join(f"${p}" if p in _KEYWORDS else p for p in dotted.split("."))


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
        locs = [f"{_name(v.name)}.{_name(v.type.literals[x])}" for x in sorted(values)]  # type: ignore[union-attr]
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
