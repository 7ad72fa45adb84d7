"""Every command block marked ``<!-- runnable -->`` in the README and the pages of ``docs/`` runs as written and
prints what it shows; every Python block of the README runs as written.

A block is a ``console`` fence: lines ``$ command`` (a trailing backslash continues a command), each followed by
the output the README shows. The block runs as one bash script in an empty folder, with the ``symsup`` of this
environment first on PATH; each command must exit 0, and its shown output, whitespace runs taken as one space
and ``...`` / ``…`` as any text, must appear in its standard output in that order.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCUMENTS = [README, *sorted((ROOT / "docs").glob("*.md"))]
MARK = "<!-- runnable -->"


@dataclass(frozen=True)
class Command:
    line: int
    text: str
    shown: str


def runnable_blocks(markdown: str, name: str = "README.md") -> list[list[Command]]:
    """The commands of each marked block of document ``name``, with the output shown after each."""
    lines = markdown.splitlines()
    blocks = []
    for i, line in enumerate(lines):
        if line.strip() != MARK:
            continue
        if not lines[i + 1].startswith("```console"):
            raise ValueError(f"{name}:{i + 1}: {MARK} is not followed by a ```console block")
        commands: list[Command] = []
        k = i + 2
        while not lines[k].startswith("```"):
            if lines[k].startswith("$ "):
                start, text = k + 1, lines[k][2:]
                while text.endswith("\\"):
                    k += 1
                    text = text[:-1] + " " + lines[k].strip()
                commands.append(Command(start, text, ""))
            elif commands:
                c = commands[-1]
                commands[-1] = Command(c.line, c.text, c.shown + lines[k] + "\n")
            k += 1
        blocks.append(commands)
    return blocks


def shown_pattern(shown: str) -> re.Pattern:
    """The shown output as a pattern: its literal pieces in order, anything between them at ``...``."""
    pieces = [" ".join(p.split()) for p in re.split(r"\.\.\.|…", shown)]
    return re.compile(".*".join(re.escape(p) for p in pieces), re.S)


def run_block(commands: list[Command], cwd: Path) -> list[tuple[int, str, str]]:
    """Run the commands in one bash process; (exit status, stdout, stderr) of each."""
    script = "".join(f"printf '@@begin {i}@@\\n'; printf '@@begin {i}@@\\n' >&2\n{c.text}\n"
                     f"printf '@@end %d@@\\n' $?; printf '@@end@@\\n' >&2\n" for i, c in enumerate(commands))
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    proc = subprocess.run(["bash", "-c", script], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    outs = re.findall(r"@@begin (\d+)@@\n(.*?)@@end (\d+)@@\n", proc.stdout, re.S)
    errs = re.findall(r"@@begin \d+@@\n(.*?)@@end@@\n", proc.stderr, re.S)
    assert len(outs) == len(errs) == len(commands), proc.stdout + proc.stderr
    return [(int(rc), out, err) for (_, out, rc), err in zip(outs, errs)]


BLOCKS = [(doc.relative_to(ROOT).as_posix(), b) for doc in DOCUMENTS
          for b in runnable_blocks(doc.read_text(encoding="utf-8"), doc.relative_to(ROOT).as_posix())]


def python_blocks(markdown: str) -> list[tuple[int, str]]:
    """(first line, code) of each ```python block."""
    return [(markdown[:m.start()].count("\n") + 2, m.group(1))
            for m in re.finditer(r"^```python\n(.*?)^```", markdown, re.S | re.M)]


PYTHON = python_blocks(README.read_text(encoding="utf-8"))


def test_the_documents_have_runnable_blocks() -> None:
    assert len(BLOCKS) >= 4 and all(b for _, b in BLOCKS)
    assert {doc for doc, _ in BLOCKS} >= {"README.md", "docs/explain.md"}
    assert len(PYTHON) >= 2


@pytest.mark.parametrize("doc, block", BLOCKS, ids=[f"{d}:{b[0].line}" for d, b in BLOCKS])
def test_block_runs_as_written(doc: str, block: list[Command], tmp_path: Path) -> None:
    for command, (rc, out, err) in zip(block, run_block(block, tmp_path)):
        where = f"{doc}:{command.line}: {command.text}"
        assert rc == 0, f"{where}: exit status {rc}\n{err}"
        assert "Traceback" not in err, f"{where}:\n{err}"
        if command.shown.strip():
            assert shown_pattern(command.shown).search(" ".join(out.split())), f"{where}: printed\n{out}"


@pytest.mark.parametrize("line, code", [pytest.param(*b, marks=[pytest.mark.slow] if "jaxsim" in b[1] else [])
                                        for b in PYTHON], ids=[f"README.md:{b[0]}" for b in PYTHON])
def test_readme_python_block_runs(line: int, code: str, tmp_path: Path) -> None:
    """A Python block of the README runs in a fresh interpreter and its asserts hold (the simulated ones, which
    compile a rollout, under ``-m slow``)."""
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=900,
                          env={**os.environ, "SYMSUP_CACHE_DIR": str(tmp_path / "cache")})
    assert proc.returncode == 0, f"README.md:{line}:\n{proc.stderr}"
    assert "assert " in code, f"README.md:{line}: the block checks nothing"


def test_the_block_parser_and_the_matcher() -> None:
    """The helpers themselves: continuation lines, outputs per command, pieces in order only."""
    text = "\n".join(["x", MARK, "```console", "$ echo a \\", "    b", "a b", "$ true", "```", "```console",
                      "$ not marked", "```"])
    (first, second), = runnable_blocks(text)
    assert (first.line, first.text, first.shown) == (4, "echo a  b", "a b\n")
    assert (second.text, second.shown) == ("true", "")
    pattern = shown_pattern("{\"a\": 1, ...}\n... z")
    assert pattern.search('{"a": 1, "b": 2} y z') and not pattern.search('z {"a": 1, "b": 2}')
    assert not pattern.search('{"a": 2}')
    with pytest.raises(ValueError, match="docs/x.md:1: "):
        runnable_blocks(f"{MARK}\n```bash\n$ x\n```", "docs/x.md")
    assert python_blocks("a\n```python\nx = 1\n```\n```python\ny\n```\n") == [(3, "x = 1\n"), (6, "y\n")]
    results = run_block([Command(1, "echo out; echo err >&2", ""), Command(2, "(exit 3)", "")], Path("/tmp"))
    assert results[0] == (0, "out\n", "err\n") and results[1][0] == 3
