"""The README's generated tables: number formatting of counts of any size, block replacement, summaries."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH))

import readme_tables  # noqa: E402
from synthesis import sci  # noqa: E402


@pytest.mark.parametrize("n, shown", [(10 ** 6, "1.00e+06"), (3 * 10 ** 15, "3.00e+15"),
                                      (314159 * 10 ** 300, "3.14e+305"), (999_600 * 10 ** 400, "1.00e+406"),
                                      (123_456 * 10 ** 2000, "1.23e+2005"), (10 ** 2000, "1.00e+2000")])
def test_sci_formats_exact_integers_of_any_size(n, shown):
    """Three significant digits and the exact exponent, beyond the float range too (no OverflowError)."""
    assert sci(n) == shown


def test_render_replaces_only_the_marked_blocks():
    text = ("intro\n<!-- generated: a -->\nold a\n<!-- /generated -->\nmiddle\n"
            "<!-- generated: b -->\nold b\n<!-- /generated -->\nend\n")
    out = readme_tables.render(text, {"a": "new a"})
    assert out == text.replace("old a", "new a")
    assert readme_tables.render(out, {"a": "new a"}) == out


def _row(family, params, tool, seconds, status="ok", product=None):
    return {"family": family, "params": params, "tool": tool, "variant": "default", "status": status,
            "seconds": seconds, "product_states": product, "cap_seconds": 60}


def test_scoreboard_picks_the_largest_size_each_tool_finished():
    rows = [_row("f", [1], "libfaudes", 1.0, product=100), _row("f", [1], "symbolic", 0.01, product=100),
            _row("f", [1], "explicit", 0.1, product=100),
            _row("f", [2], "libfaudes", 50.0, product=10 ** 5), _row("f", [2], "symbolic", 0.1, product=10 ** 5),
            _row("f", [2], "explicit", 0.5, product=10 ** 5),
            _row("f", [3], "libfaudes", 60, status="timeout", product=10 ** 7),
            _row("f", [3], "symbolic", 2.0, product=10 ** 7)]
    data = {"rows": rows, "settings": {"cap": 60, "command": "c"}, "finished_at": "t", "machine": {}}
    line = readme_tables.scoreboard(data).splitlines()[-1]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[:4] == ["f", "2", "100000", "50.0"]
    assert cells[6] == "**500×**"
    assert cells[7:] == ["3", "1.00e+07", "2.000"]
    worst = readme_tables.symbolic_vs_explicit(data)
    assert "0.20" in worst and "[2]" in worst  # 0.1 / 0.5 beats 0.01 / 0.1 only above 10^4 states
