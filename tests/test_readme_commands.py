"""Every README command block marked ``<!-- runnable -->`` runs as written and prints what it shows.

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

README = Path(__file__).resolve().parents[1] / "README.md"
MARK = "<!-- runnable -->"


@dataclass(frozen=True)
class Command:
    line: int
    text: str
    shown: str


def runnable_blocks(markdown: str) -> list[list[Command]]:
    """The commands of each marked block, with the output shown after each."""
    lines = markdown.splitlines()
    blocks = []
    for i, line in enumerate(lines):
        if line.strip() != MARK:
            continue
        if not lines[i + 1].startswith("```console"):
            raise ValueError(f"README.md:{i + 1}: {MARK} is not followed by a ```console block")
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


BLOCKS = runnable_blocks(README.read_text(encoding="utf-8"))


def test_the_readme_has_runnable_blocks() -> None:
    assert len(BLOCKS) >= 4 and all(BLOCKS)


@pytest.mark.parametrize("block", BLOCKS, ids=[f"README.md:{b[0].line}" for b in BLOCKS])
def test_readme_block_runs_as_written(block: list[Command], tmp_path: Path) -> None:
    for command, (rc, out, err) in zip(block, run_block(block, tmp_path)):
        where = f"README.md:{command.line}: {command.text}"
        assert rc == 0, f"{where}: exit status {rc}\n{err}"
        assert "Traceback" not in err, f"{where}:\n{err}"
        if command.shown.strip():
            assert shown_pattern(command.shown).search(" ".join(out.split())), f"{where}: printed\n{out}"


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
    with pytest.raises(ValueError, match="README.md:1: "):
        runnable_blocks(f"{MARK}\n```bash\n$ x\n```")
    results = run_block([Command(1, "echo out; echo err >&2", ""), Command(2, "(exit 3)", "")], Path("/tmp"))
    assert results[0] == (0, "out\n", "err\n") and results[1][0] == 3
