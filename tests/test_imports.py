"""The import graph of symsup and jaxsim: no cycles (lazy imports inside functions included; imports under
``TYPE_CHECKING`` excluded) and no import of another module's private names."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("symsup", "jaxsim")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every Python module and native extension of the packages (an extension by its C source, ``_saturation.c``,
    built or not)."""
    found = {module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}
    for pkg in PACKAGES:
        for c in (ROOT / pkg).rglob("*.c"):
            found[module_name(c)] = c
    return found


def _type_checking_only(tree: ast.AST) -> set[int]:
    """ids of the import nodes inside ``if TYPE_CHECKING:`` blocks."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            out |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    return out


def imports(mods: dict[str, Path]) -> tuple[dict[str, set[str]], list[tuple[str, str, str]]]:
    """(module → the modules it imports, anywhere in its body; [(module, from, private name)] of imports of
    another module's ``_names``: private modules of the importer's own package are its own)."""
    edges: dict[str, set[str]] = {m: set() for m in mods}
    private = []
    for m, path in mods.items():
        if path.suffix != ".py":
            continue
        tree = ast.parse(path.read_text())
        skip = _type_checking_only(tree)
        package = m if path.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(tree):
            if id(node) in skip or not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            if isinstance(node, ast.Import):
                targets = [(a.name, None) for a in node.names]
            else:
                base = node.module or ""
                if node.level:
                    up = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                    base = ".".join(up + ([node.module] if node.module else []))
                targets = [(f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base, a.name) for a in node.names]
            for target, name in targets:
                t = target
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                if t and t != m:
                    edges[m].add(t)
                own_module = t == f"{base}.{name}" and base == package      # the package's own private module
                if t and name and name.startswith("_") and not name.startswith("__") and not own_module:
                    private.append((m, t, name))
    return edges, private


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    edges, _ = imports(modules())
    assert cycles(edges) == []


def test_no_imports_of_other_modules_private_names():
    _, private = imports(modules())
    assert private == []


def test_the_scanner_sees_cycles_lazy_imports_and_private_names(tmp_path):
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []
    pkg = tmp_path / "p"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "x.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from p import y\n"
                              "def f():\n    from p.y import _hidden\n")
    (pkg / "y.py").write_text("from p import x\n_hidden = 1\n")
    mods = {".".join(p.relative_to(tmp_path).with_suffix("").parts): p for p in pkg.rglob("*.py")}
    mods["p"] = mods.pop("p.__init__")
    edges, private = imports(mods)
    assert edges["p.x"] == {"p.y"} and edges["p.y"] == {"p.x"}       # the lazy import counts, TYPE_CHECKING not
    assert cycles(edges) == [["p.x", "p.y"]] and private == [("p.x", "p.y", "_hidden")]
