"""The reduction benchmark's tables (benchmarks/reduction.py, the README's ``reduction`` block): verdicts
against TCT, statuses, the guard table, and the |S| agreement check."""
from __future__ import annotations

import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH))

import readme_tables  # noqa: E402
import reduction  # noqa: E402

MACHINE = {"git": "abc", "cpu": "cpu", "cores": 2, "versions": {}}


def _row(params, tool, reduced, states=100, status="ok", seconds=0.5, **extra):
    return {"family": "f", "params": params, "tool": tool, "status": status, "cap_seconds": 60,
            "controlled_states": states if status == "ok" else None, "reduced_states": reduced,
            "reduced_transitions": 10, "seconds": seconds, **extra}


def _data(rows):
    return {"rows": rows, "settings": {"cap": 60, "command": "c"}, "finished_at": "t", "machine": MACHINE}


def _cells(line):
    return [c.strip() for c in line.strip("|").split("|")]


def test_verdicts_and_statuses():
    rows = [_row([1], "symsup", 3), _row([1], "tct", 3), _row([1], "libfaudes", 2, verified=False),
            _row([2], "symsup", 5), _row([2], "tct", 7), _row([2], "libfaudes", None, status="crash"),
            _row([3], "symsup", 9), _row([3], "tct", None, status="timeout"),
            _row([4], "symsup", 8), _row([4], "tct", 7)]
    lines = reduction.table(_data(rows)).splitlines()[4:]
    assert _cells(lines[0])[3:6] == ["3", "3", "2 ✗"] and _cells(lines[0])[-1] == "yes"
    assert _cells(lines[1])[-1] == "yes (smaller)" and _cells(lines[1])[5] == "crash"
    assert _cells(lines[2])[4] == "timeout (> 60 s)" and _cells(lines[2])[-1] == "–" and _cells(lines[2])[7] == "> 60"
    assert _cells(lines[3])[-1] == "**no**"
    assert reduction.disagreements(_data(rows)) == []
    assert reduction.disagreements(_data([_row([1], "symsup", 3), _row([1], "tct", 3, states=99)]))


def test_guard_table_and_readme_block():
    guards = _data([{"family": "escet", "params": "m.cif", "status": "ok", "controlled_states": "12", "events": 2,
                     "seconds": 0.01, "guard_nodes": {"full": 30, "restricted": 9, "reduced": 6},
                     "guard_variables": {"full": 8, "reduced": 3}},
                    {"family": "g", "params": [4], "status": "timeout", "cap_seconds": 60}])
    block = readme_tables.reduction_block(_data([_row([1], "symsup", 3)]), guards)
    lines = block.splitlines()
    row = next(line for line in lines if line.startswith("| m.cif"))
    assert _cells(row)[3:8] == ["30", "9", "6", "5.0×", "8 → 3"]
    assert any(line.startswith("| g 4 | timeout") for line in lines)
    assert readme_tables.reduction_block(_data([_row([1], "symsup", 3)]), None).count("\n\n") == 1
