"""The synthesis benchmark suite: the Problem → TCT conversion and the runner's caps (fast), and
``benchmarks/synthesis.py --quick`` end to end (a minute or two: the CI smoke check, in the default run)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BENCH = REPO / "benchmarks"
sys.path.insert(0, str(BENCH))

TOOLS = {"explicit", "symbolic", "libfaudes", "tct"}
STATUSES = {"ok", "timeout", "memory", "unsupported"}
ROW_KEYS = {"family", "params", "tool", "plant_states", "controlled_states", "seconds", "peak_rss_mb",
            "peak_nodes", "status"}


def _problems():
    from symsup.examples.random_models import random_problem
    from symsup.examples.textbook import dining_philosophers, small_factory, small_factory_chain, transfer_line_chain
    from symsup.examples.towers import cat_mouse_tower
    from symsup.model.automaton import Automaton
    from symsup.model.problem import Problem
    yield "small_factory(1)", small_factory(1)
    yield "small_factory_chain(3,2)", small_factory_chain(3, 2)
    yield "transfer_line_chain(2)", transfer_line_chain(2)
    yield "dining_philosophers(4)", dining_philosophers(4)
    yield "cat_mouse_tower(1,1)", cat_mouse_tower(1, 1)
    # an initial state that is not state 0, an event in an alphabet on no transition, no specification
    a = Automaton.build("A", {"go": True, "stop": False, "never": True},
                        [("busy", "stop", "idle"), ("idle", "go", "busy")], "idle", ["idle"],
                        states=["busy", "idle"])
    b = Automaton.build("B", {"go": True, "never": True, "u": False},
                        [("0", "go", "1"), ("1", "u", "0"), ("1", "never", "0")], "0", ["0"])
    yield "initial-not-0 + unused event", Problem([a, b], [])
    spec = Automaton.build("E", {"go": True, "u": False}, [("0", "go", "1"), ("1", "go", "0")], "0", ["0"])
    yield "spec with unused event", Problem([a, b], [spec])
    for seed in range(12):
        yield f"random_problem({seed})", random_problem(seed)


@pytest.mark.parametrize("name,problem", list(_problems()), ids=lambda x: x if isinstance(x, str) else "")
def test_tct_agrees_with_explicit(name, problem, tmp_path):
    import pitct  # noqa: F401  (a declared test dependency)
    from symsup.explicit import plant_states, synthesize
    from symsup.io.tct_bridge import supcon
    res = supcon(problem, str(tmp_path / "tct"))
    assert res["controlled_states"] == synthesize(problem).controlled_states, name
    assert res["plant_states"] == plant_states(problem), name


def test_tct_event_codes():
    from symsup.examples.textbook import small_factory
    from symsup.io.tct_bridge import event_codes
    p = small_factory(1)
    codes = event_codes(p)
    assert len(set(codes.values())) == len(codes)
    for e in p.events:
        assert codes[e.name] % 2 == (1 if e.controllable else 0)


def test_runner_statuses():
    import runner
    code = ("import sys; sys.path.insert(0, {d!r}); import runner, time\n"
            "def f():\n{body}\n"
            "runner.worker(f)\n")

    def run(body, **kw):
        script = code.format(d=str(BENCH), body=body)
        return runner.measure(["-c", script], **kw)

    ok = run("    runner.emit({'status': 'ok', 'seconds': 0.0, 'controlled_states': 3})", cap=60)
    assert ok["status"] == "ok" and ok["controlled_states"] == 3 and ok["peak_rss_mb"] > 0
    slow = run("    time.sleep(30)", cap=1)
    assert slow["status"] == "timeout" and slow["seconds"] == 1
    big = run("    x = bytearray(2 * 1024 ** 3)", cap=60, mem_cap_mb=1024)
    assert big["status"] == "memory"
    crash = run("    raise ValueError('boom')", cap=60)
    assert crash["status"] == "error" and "boom" in crash["error"]


def test_runner_keeps_a_measurement_reported_before_the_cap():
    """How a finished child is read (no process, no timing): a cap or a kill after the measurement keeps it."""
    from runner import outcome
    reported = '{"status": "ok", "seconds": 0.1, "controlled_states": 7}\n'
    late = outcome(reported, "", -9, timed_out=True, cap=3, wall=3.2)
    assert (late["status"], late["seconds"], late["controlled_states"]) == ("ok", 0.1, 7)
    silent = outcome("progress\n", "", -9, timed_out=True, cap=3, wall=3.2, hwm=12.5)
    assert (silent["status"], silent["seconds"], silent["peak_rss_mb"]) == ("timeout", 3, 12.5)
    killed = outcome("", "", -9, timed_out=False, cap=3, wall=1.0, memory_capped=True)
    assert killed["status"] == "memory"
    crashed = outcome("", "Traceback\nValueError: boom\n", 1, timed_out=False, cap=3, wall=1.0)
    assert crashed["status"] == "error" and crashed["error"] == "ValueError: boom"
    unlabelled = outcome('{"seconds": 0.5}\n', "", 0, timed_out=False, cap=3, wall=1.0)
    assert unlabelled["status"] == "ok"


@pytest.mark.timeout(600)
def test_quick_suite(tmp_path):
    out = tmp_path / "quick.json"
    p = subprocess.run([sys.executable, str(BENCH / "synthesis.py"), "--quick", "--json", str(out)],
                       capture_output=True, text=True, timeout=540, cwd=REPO)
    assert p.returncode == 0, p.stderr[-3000:]
    data = json.loads(out.read_text())
    machine = data["machine"]
    assert machine["cores"] >= 1 and machine["python"]
    for m in ("dd", "faudes", "pitct", "numpy"):
        assert m in machine["versions"]
    rows = data["rows"]
    assert rows
    assert {r["tool"] for r in rows} == TOOLS
    families = {r["family"] for r in rows}
    assert {"small-factory", "transfer-line", "dining-philosophers", "cat-mouse-tower", "manipulation"} <= families
    seen: dict[tuple, set] = {}
    for r in rows:
        assert ROW_KEYS <= set(r), r
        assert r["status"] in STATUSES, r
        if r["status"] == "ok":
            assert isinstance(r["controlled_states"], int) and r["seconds"] >= 0 and r["peak_rss_mb"] > 0
            seen.setdefault((r["family"], json.dumps(r["params"])), set()).add(r["controlled_states"])
        if r["tool"] == "symbolic" and r["status"] == "ok":
            assert r["peak_nodes"] > 0
    assert all(len(v) == 1 for v in seen.values()), {k: v for k, v in seen.items() if len(v) > 1}
    assert data["disagreements"] == []
    # every family was finished by at least two tools at its smallest size (the ladders run smallest first)
    for f in families:
        smallest = json.dumps(next(r["params"] for r in rows if r["family"] == f))
        assert len({r["tool"] for r in rows if r["family"] == f and json.dumps(r["params"]) == smallest
                    and r["status"] == "ok"}) >= 2, f
    assert out.with_suffix(".md").read_text().count("\n|") > 5
    assert out.with_suffix(".png").stat().st_size > 1000
