"""The two mutmut runs of scripts/mutants.sh and where they live.

``symsup``: the checkout itself, configured by pyproject's ``[tool.mutmut]`` (workers forked from the process
that ran the suite: fast). ``jaxsim``: a copy of the checkout in ``../symsup-jaxsim-src`` whose ``[tool.mutmut]``
is the same with ``[tool.symsup.mutants-jaxsim]``'s keys replaced (workers forked from a clean server: a child
forked after JAX started its thread pools would hang). ``python scripts/mutants_projects.py prepare`` refreshes
the copy and the non-Python files of both mutants folders (mutmut copies the sources once and then tracks only
.py files) and prints one ``NAME DIR`` line per run."""
from __future__ import annotations

import filecmp
import shutil
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
JAXSIM_COPY = ROOT.parent / "symsup-jaxsim-src"


@dataclass(frozen=True)
class Project:
    name: str
    root: Path     # where mutmut runs
    config: dict   # its [tool.mutmut]

    @property
    def mutants(self) -> Path:
        return (self.root / self.config["mutants_dir"]).resolve()


def projects() -> list[Project]:
    tool = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]
    base = tool["mutmut"]
    return [Project("symsup", ROOT, base),
            Project("jaxsim", JAXSIM_COPY, {**base, **tool["symsup"]["mutants-jaxsim"]})]


def _toml(value: object) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} as TOML")


def _pyproject_with(config: dict) -> str:
    """pyproject.toml's text with its [tool.mutmut] table replaced by ``config``."""
    lines, out, skipping = (ROOT / "pyproject.toml").read_text().splitlines(), [], False
    for line in lines:
        if line.startswith("["):
            skipping = line.strip() == "[tool.mutmut]"
            if skipping:
                out += ["[tool.mutmut]", *(f"{k} = {_toml(v)}" for k, v in config.items())]
        if not skipping:
            out.append(line)
    return "\n".join(out) + "\n"


def _copy_tree(src: Path, dst: Path) -> None:
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


def _sync_resources(p: Project) -> None:
    """Non-Python files of the sources (the CIF grammar, bundled models, the compiled kernel) into the mutants."""
    if not p.mutants.is_dir():
        return
    for root in p.config["source_paths"]:
        for f in (p.root / root).rglob("*"):
            if f.is_file() and f.suffix not in (".py", ".pyc") and "__pycache__" not in f.parts:
                t = p.mutants / f.relative_to(p.root)
                if not t.exists() or not filecmp.cmp(f, t, shallow=False):
                    t.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(f, t)


def prepare() -> list[Project]:
    runs = projects()
    jax = next(p for p in runs if p.name == "jaxsim")
    jax.root.mkdir(exist_ok=True)
    for d in {*jax.config["source_paths"], "tests/"}:
        _copy_tree(ROOT / d, jax.root / d)
    new = _pyproject_with(jax.config)
    target = jax.root / "pyproject.toml"
    if not target.exists() or target.read_text() != new:  # unchanged text keeps mutmut's cache valid
        target.write_text(new)
    for p in runs:
        _sync_resources(p)
    return runs


if __name__ == "__main__":
    if sys.argv[1:] != ["prepare"]:
        sys.exit("usage: mutants_projects.py prepare")
    for p in prepare():
        print(p.name, p.root)
