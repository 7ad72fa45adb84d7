"""The command's exit statuses end to end (docs/cli.md, "Exit statuses"): the process's status, its one line on
stderr, and never a Python traceback, for 0 (success), 2 (bad input), 3 (a budget ran out), 130 (interrupted)
and 1 (internal failure), on the shipped models (symsup/examples/data, ../shared/models/cif) and on every
engine of the suite (tests/engines/engines.py: explicit, symbolic with CUDD, symbolic with autoref).

The commands run as ``python -m symsup`` (as tests/test_cli.py runs it), so the status is the one
``symsup/__main__.py`` hands to ``sys.exit``; one test runs the installed console script too.
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from symsup.cli import main

sys.path.insert(0, str(Path(__file__).parent / "engines"))  # the suite's engine list, under --import-mode=importlib
from engines import ENGINES, Engine  # noqa: E402

SYMSUP = [sys.executable, "-m", "symsup"]
DATA = Path(__file__).resolve().parents[1] / "symsup" / "examples" / "data"
MANIPULATION = DATA / "manipulation4"  # the seed's four-agent problem as .gen files (277,830 controlled states)
ENV = {k: v for k, v in os.environ.items() if k != "SYMSUP_DEBUG"}  # SYMSUP_DEBUG=1 would show tracebacks
ENGINE_IDS = [e.name for e in ENGINES]


def engine_flags(engine: Engine) -> list[str]:
    """The engine as command-line flags: ``--method`` and its options (``--backend autoref``, ...)."""
    return ["--method", engine.method, *(x for k, v in engine.options.items()
                                         for x in (f"--{k.replace('_', '-')}", str(v)))]


def symsup(*argv: object, command: list[str] = SYMSUP, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([*command, *map(str, argv)], capture_output=True, text=True, env=ENV, timeout=timeout)


def one_line(r: subprocess.CompletedProcess) -> str:
    """The one line a failed ``-q`` run prints on stderr (nothing on stdout, no traceback)."""
    assert "Traceback" not in r.stderr, r.stderr
    assert r.stdout == "", r.stdout
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    return lines[0]


@pytest.fixture
def benchmark(shared_dir):
    """An ESCET benchmark model of ../shared by its path under models/cif/benchmarks."""
    return lambda name: shared_dir / "models" / "cif" / "benchmarks" / name


def gen_files() -> tuple[list[Path], list[Path]]:
    return sorted(MANIPULATION.glob("plant_*.gen")), sorted(MANIPULATION.glob("spec_*.gen"))


# -- 0: success -------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_success_exits_0(engine, benchmark):
    r = symsup("synth", benchmark("dining_philosophers/dining_philosophers.cif"), *engine_flags(engine), "--json", "-q")
    assert (r.returncode, r.stderr) == (0, "")
    result = json.loads(r.stdout)
    assert (result["plant_states"], result["controlled_states"], result["controlled_transitions"]) == (243, 241, 935)
    assert result["method"] == engine.method and result.get("backend") == engine.options.get("backend")


def test_gen_problem_exits_0():
    """The shipped .gen problem, with the default engine (no flags)."""
    plants, specs = gen_files()
    r = symsup("synth", "--plant", *plants, "--spec", *specs, "--json", "-q")
    assert (r.returncode, r.stderr) == (0, "")
    assert json.loads(r.stdout)["controlled_states"] == 277830


def test_status_1_is_only_an_internal_error(tmp_path):
    """docs/cli.md: status 1 is an internal failure, one line ``symsup: internal error: ...``; a known limit is
    bad input (2) or a budget (3), and -o is checked before any work. The shipped problem's supervisor
    (277,830 states) written as .gen with the default (symbolic) engine; the explicit engine writes it."""
    plants, specs = gen_files()
    r = symsup("synth", "--plant", *plants, "--spec", *specs, "-q", "-o", tmp_path / "SUP.gen")
    assert r.returncode != 1 or one_line(r).startswith("symsup: internal error: "), r.stderr


def test_empty_supervisor_exits_0(shared_dir):
    """An empty supervisor is a success (docs/cli.md): exit 0, ``"empty": true``."""
    r = symsup("synth", shared_dir / "models/cif/datasynth-tests/no_marked1.cif", "--json", "-q")
    assert (r.returncode, r.stderr) == (0, "")
    assert json.loads(r.stdout)["empty"] is True


# -- 2: bad input -----------------------------------------------------------------------------------------------------
def _corrupt(source: Path, target: Path, old: str, new: str) -> int:
    """Copy ``source`` to ``target`` with the first ``old`` replaced by ``new``; the 1-based line it is on."""
    text = source.read_text()
    at = text.index(old)
    target.write_text(text[:at] + new + text[at + len(old):])
    return text.count("\n", 0, at) + 1


def test_malformed_cif_model_exits_2_naming_file_and_line(benchmark, tmp_path):
    path = tmp_path / "dp.cif"
    line = _corrupt(benchmark("dining_philosophers/dining_philosophers.cif"), path, "edge take_right goto taken;",
                    "edge take_right goto nowhere;")
    r = symsup("synth", path, "-q")
    assert r.returncode == 2
    assert re.fullmatch(rf"{re.escape(str(path))}:{line}:\d+: unknown location 'nowhere'.*", one_line(r))


def test_malformed_gen_file_exits_2_naming_file_and_line(tmp_path):
    plants, specs = gen_files()
    bad = tmp_path / plants[0].name
    line = _corrupt(plants[0], bad, '"Approaching" "retract_1" "Free"', '"Approaching" "retract_1" "Nowhere"')
    r = symsup("synth", "--plant", bad, *plants[1:], "--spec", *specs, "-q")
    assert r.returncode == 2
    assert one_line(r) == f"{bad}:{line}: undeclared state 'Nowhere'"


def test_missing_file_exits_2(tmp_path):
    missing = tmp_path / "missing.gen"
    r = symsup("synth", "--plant", missing, "-q")
    assert r.returncode == 2 and one_line(r).startswith(f"{missing}: ")


def test_usage_error_exits_2():
    """argparse's usage error: the usage line, then the error line; no traceback."""
    r = symsup("synth", "--time-limit", "0", "-q")
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stdout == ""
    assert r.stderr.splitlines()[-1] == ("symsup synth: error: argument --time-limit: expected a positive finite "
                                         "number of seconds, got '0'")


# -- 3: a budget ran out ----------------------------------------------------------------------------------------------
# sudoku: 15.8 million controlled states, 95,584 peak BDD nodes, about 2 s for the symbolic engine (benchmarks/
# results/cif_models.md): its encoding alone needs thousands of nodes and far more than a millisecond, so the
# budgets below run out on every machine, and the same place every time.
SUDOKU = "sudoku/sudoku.cif"
NODE_LIMIT = {"explicit": r"symsup: explicit: more than 100 states \(raise max_states, or use --method symbolic\)",
              "symbolic": r"symsup: node limit of 100 live BDD nodes exceeded during encoding \(\d+ live nodes, .*\)"}


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_node_budget_exits_3(engine, benchmark):
    r = symsup("synth", benchmark(SUDOKU), *engine_flags(engine), "--max-nodes", "100", "-q")
    assert r.returncode == 3
    assert re.fullmatch(NODE_LIMIT[engine.method], one_line(r))


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_time_budget_exits_3(engine, benchmark):
    r = symsup("synth", benchmark(SUDOKU), *engine_flags(engine), "--time-limit", "0.001", "-q")
    assert r.returncode == 3
    prefix = "symsup: explicit: " if engine.method == "explicit" else "symsup: "
    assert re.fullmatch(rf"{re.escape(prefix)}time limit of 0\.001 s exceeded during \S.*", one_line(r))


def test_installed_command_exits_3(benchmark, require):
    """The console script pip installed (``symsup``, beside the interpreter) hands the status on too."""
    script = Path(sys.executable).parent / "symsup"
    require(script.exists(), f"{script} (the installed command) is missing")
    r = symsup("synth", benchmark(SUDOKU), "--max-nodes", "100", "-q", command=[str(script)])
    assert r.returncode == 3 and re.fullmatch(NODE_LIMIT["symbolic"], one_line(r))


def test_supervisor_too_large_to_write_explicitly_exits_3(tmp_path):
    """The shipped problem's symbolic supervisor (277,830 states) is more than the 200,000 states
    (symsup.supervisor.MAX_EXPLICIT_STATES) the symbolic engine lists explicitly, so -o SUP.gen cannot write it:
    a resource limit (3), one line naming the limit and the ways around it, and no file written. (The explicit
    engine writes it, a file of about 490 MB: not run here.)"""
    plants, specs = gen_files()
    r = symsup("synth", "--plant", *plants, "--spec", *specs, "-q", "-o", tmp_path / "SUP.gen")
    assert r.returncode == 3
    line = one_line(r)
    assert line.startswith("symsup: the supervisor has 277830 states, more than the limit of 200000 for listing it "
                           "explicitly (states, transitions, a .gen automaton); keep it symbolic "), line
    assert "--method explicit" in line and "as CIF" in line, line
    assert os.listdir(tmp_path) == []


def test_explicit_listing_limit_is_a_budget(benchmark):
    """In process: the symbolic supervisor lists itself (an automaton, its states, transitions and marked rows)
    within ``max_states`` and raises BudgetExceeded (status 3) past it."""
    import symsup as package
    from symsup.errors import BudgetExceeded
    from symsup.cif import load
    sup = package.synthesize(load(benchmark("dining_philosophers/dining_philosophers.cif")))
    n = sup.controlled_states
    assert n == 241 and len(sup.to_automaton("S", max_states=n).states) == n
    for listing in (lambda k: sup.to_automaton("S", max_states=k), sup.state_tuples, sup.transitions,
                    sup.marked_rows):
        with pytest.raises(BudgetExceeded, match=rf"^the supervisor has {n} states, more than the limit of "
                                                 rf"{n - 1} for listing it explicitly ") as info:
            listing(n - 1)
        assert info.value.exit_status == 3


def test_out_of_memory_exits_3(monkeypatch, capsys):
    """Memory exhausted is a budget too (docs/cli.md). In process, with a MemoryError raised where the
    synthesis runs: no model exhausts memory deterministically and fast."""
    import symsup as package

    def exhausted(*args, **kwargs):
        raise MemoryError
    monkeypatch.setattr(package, "synthesize", exhausted)
    plants, specs = gen_files()
    assert main(["synth", "--plant", *map(str, plants), "--spec", *map(str, specs), "-q"]) == 3
    out, err = capsys.readouterr()
    assert (out, err) == ("", "symsup: out of memory\n")


# -- 130: interrupted -------------------------------------------------------------------------------------------------
# Models each engine works on for far longer than the test waits (benchmarks/results/cif_models.md): the
# symbolic engine exceeds 60 s on bridge/requirements.cif and prints progress after about a second; the explicit
# engine enumerates production_cell's 114 million states, with progress after about 2 s.
LONG = {"explicit": "production_cell/production_cell.cif", "symbolic": "bridge/requirements.cif"}
PROGRESS = re.compile(r"(symbolic|explicit)[ :]")


# Known and reported, not fixed here: an interrupt that lands inside dd.autoref's reference counting (dd.bdd's
# pure-Python nodes, a Function's __init__ or __del__) is mishandled there. Raised inside a __del__, the
# KeyboardInterrupt is swallowed (Python's "Exception ignored in" report) and the synthesis runs on; a Function cut
# short in __init__ fails in its __del__ later; the manager's __del__ finds counts gone wrong (a KeyError, "nodes
# still referenced upon shutdown"); dd.bdd warns about a decref of a node whose count is 0. With the autoref
# backend the test therefore repeats SIGINT (as a user would press Ctrl-C again) and sets aside exactly these
# reports: a __del__ failure whose traceback runs in dd only, a warning issued in dd. Any other traceback or line
# fails it. Explicit and CUDD: one SIGINT, nothing set aside.
DD_WARNING = re.compile(r"\S*/dd/\w+\.py:\d+: \w*Warning: ")
OWN = re.compile(r"(symsup|symbolic|explicit)[ :]|Exception ignored in: ")  # the lines a dd report ends before


def without_dd_reports(lines: list[str]) -> list[str]:
    """``lines`` less dd's reports of an interrupt (see above)."""
    out, i = [], 0
    while i < len(lines):
        if lines[i].startswith("Exception ignored in: <function ") and lines[i + 1:i + 2] == [
                "Traceback (most recent call last):"]:
            j = i + 2
            frames = []
            while j < len(lines) and (lines[j].startswith("  ") or not lines[j]):
                frames += [lines[j]] if lines[j].startswith("  File ") else []
                j += 1
            if frames and all("/dd/" in f for f in frames):
                j += 1  # the exception; its message may run over several lines
                while j < len(lines) and not OWN.match(lines[j]):
                    j += 1
                i = j
                continue
        if DD_WARNING.match(lines[i]) and lines[i + 1:i + 2] == ["  warnings.warn("]:
            i += 2
            continue
        out.append(lines[i])
        i += 1
    return out


def _default_sigint() -> None:  # a child of a shell that ignores SIGINT (a background job) would inherit that
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_interrupt_exits_130(engine, benchmark, tmp_path):
    """SIGINT once the synthesis runs (its first progress line): exit 130, ``symsup: interrupted`` after the
    progress lines, and the output file given with -o is left as it was (docs/cli.md, "Output files")."""
    autoref = engine.options.get("backend") == "autoref"
    target = tmp_path / "controlled.cif"
    target.write_text("old\n")
    proc = subprocess.Popen([*SYMSUP, "synth", str(benchmark(LONG[engine.method])), *engine_flags(engine), "-o",
                             str(target)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                            preexec_fn=_default_sigint)
    lines: list[str] = []
    started = threading.Event()

    def read() -> None:
        for line in proc.stderr:
            lines.append(line.rstrip("\n"))
            if PROGRESS.match(line):
                started.set()
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert started.wait(60), f"no progress line within 60 s: {lines}"
        for _ in range(10 if autoref else 1):  # autoref: see without_dd_reports
            proc.send_signal(signal.SIGINT)
            try:
                code = proc.wait(timeout=3 if autoref else 30)
                break
            except subprocess.TimeoutExpired:
                continue
        else:
            pytest.fail(f"still running after SIGINT: {lines}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    reader.join(10)
    if autoref:
        lines = without_dd_reports(lines)
    err = "\n".join(lines)
    assert code == 130, err
    assert "Traceback" not in err and lines[-1] == "symsup: interrupted", err
    assert all(PROGRESS.match(line) for line in lines[:-1]), err
    assert proc.stdout.read() == ""
    assert target.read_text() == "old\n" and os.listdir(tmp_path) == [target.name]  # no temporary file left


# -- 1: internal failure ----------------------------------------------------------------------------------------------
# No input provokes one from outside: every error the package raises on purpose is a SymsupError (2 or 3), and
# the suites' fuzzers (tests/cif/test_fuzz.py, tests/io/test_gen_fuzz.py) hunt for the others. So a RuntimeError
# is raised where the synthesis runs, by monkeypatching symsup.synthesize: in process, and in a child process that
# patches it and then runs ``python -m symsup`` (runpy), for the process's status.
INTERNAL = """\
import runpy, symsup
def synthesize(*args, **kwargs):
    raise RuntimeError("injected failure")
symsup.synthesize = synthesize
runpy.run_module("symsup", run_name="__main__")
"""


def test_internal_error_exits_1(benchmark):
    """End to end (see above: the failure is injected with a patched symsup.synthesize)."""
    r = symsup("synth", benchmark("dining_philosophers/dining_philosophers.cif"), "-q",
               command=[sys.executable, "-c", INTERNAL])
    assert r.returncode == 1
    assert one_line(r) == "symsup: internal error: RuntimeError: injected failure"


def test_internal_error_in_process_and_debug_traceback(monkeypatch, capsys):
    """In process (a patched symsup.synthesize raises): ``main`` returns 1 with the one line; with
    SYMSUP_DEBUG=1 the exception propagates (the traceback)."""
    import symsup as package

    def synthesize(*args, **kwargs):
        raise RuntimeError("injected failure")
    monkeypatch.setattr(package, "synthesize", synthesize)
    monkeypatch.delenv("SYMSUP_DEBUG", raising=False)
    plants, specs = gen_files()
    argv = ["synth", "--plant", *map(str, plants), "--spec", *map(str, specs), "-q"]
    assert main(argv) == 1
    assert capsys.readouterr() == ("", "symsup: internal error: RuntimeError: injected failure\n")
    monkeypatch.setenv("SYMSUP_DEBUG", "1")
    with pytest.raises(RuntimeError, match="injected failure"):
        main(argv)
