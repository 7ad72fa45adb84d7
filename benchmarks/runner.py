"""The benchmarks' shared runner: every measurement in its own child process, under a wall-clock cap and an
address-space cap, with its peak resident memory.

The parent side is :func:`measure`: it starts ``python -W ignore <argv>`` (a worker entry point of the calling
script), applies ``RLIMIT_AS`` in the child before it runs, waits at most ``cap`` seconds (then reads the child's
peak RSS from ``/proc`` and kills its process group) and returns a dict with ``status`` one of ``ok``,
``timeout``, ``memory``, ``error`` and whatever the child reported.

The child side is :func:`emit` (print one JSON object as a line: later lines update earlier ones, so a child can
report its measurement first and optional extras after it, and a cap that falls in between keeps the
measurement) and :func:`worker`, which runs a function and turns ``MemoryError`` and
:class:`symsup.errors.BudgetExceeded` into the statuses above.  Each emitted line carries ``peak_rss_mb``, the
child's own peak RSS at that moment (``getrusage(RUSAGE_SELF)``).

:class:`Ladder` implements the stopping rule: a tool that did not finish a size of a family is not run on the
larger sizes of that family.
"""
from __future__ import annotations

import json
import os
import platform
import resource
import signal
import subprocess
import sys
import time
from typing import Any
from collections.abc import Callable

MEMORY_MARKERS = ("MemoryError", "std::bad_alloc", "Cannot allocate memory", "out of memory", "Out of memory",
                  "CUDD: out of memory", "mmap failed")


def _rss_mb_self() -> float:
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)  # ru_maxrss is in KiB on Linux


def emit(record: dict[str, Any]) -> None:
    """Child side: report ``record`` (plus the peak RSS so far) as one JSON line on stdout."""
    print(json.dumps({**record, "peak_rss_mb": _rss_mb_self()}), flush=True)


def worker(fn: Callable[[], None]) -> None:
    """Child side: run ``fn`` (which calls :func:`emit`), mapping resource failures to statuses."""
    from symsup.errors import BudgetExceeded, SymsupError
    try:
        fn()
    except MemoryError:
        emit({"status": "memory", "error": "MemoryError"})
    except BudgetExceeded as exc:
        emit({"status": "timeout" if "time limit" in str(exc) else "memory", "error": str(exc)[:200]})
    except SymsupError as exc:  # a deliberate refusal, e.g. a product too large for the explicit engine's index
        emit({"status": "unsupported", "error": str(exc)[:200]})


def _vmhwm_mb(pid: int) -> float | None:
    """Peak RSS of a live process from /proc (VmHWM), in MiB."""
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmHWM:"):
                return round(int(line.split()[1]) / 1024.0, 1)
    except OSError:
        return None
    return None


def measure(argv: list[str], cap: float, mem_cap_mb: float | None = None,
            env: dict[str, str] | None = None) -> dict[str, Any]:
    """Run ``python -W ignore *argv`` as a child under the caps; its merged JSON lines plus ``status`` and
    ``wall_seconds`` (the child's whole life, including interpreter start and imports)."""
    limit = None if not mem_cap_mb else int(mem_cap_mb * 1024 * 1024)

    def preexec() -> None:
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    t = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-W", "ignore", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, preexec_fn=preexec, start_new_session=True, env=env)
    timed_out, hwm = False, None
    try:
        out, err = p.communicate(timeout=cap)
    except subprocess.TimeoutExpired:
        timed_out, hwm = True, _vmhwm_mb(p.pid)
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, err = p.communicate()
    wall = round(time.perf_counter() - t, 3)
    return outcome(out, err, p.returncode, timed_out, cap, wall, hwm, memory_capped=limit is not None)


def outcome(out: str, err: str, returncode: int, timed_out: bool, cap: float, wall: float,
            hwm: float | None = None, memory_capped: bool = False) -> dict[str, Any]:
    """The result of a finished child: its merged JSON lines, ``status`` (ok, timeout, memory, error) and
    ``wall_seconds``; a measurement reported before a cap or a crash is kept."""
    result: dict[str, Any] = {}
    for line in out.splitlines():
        if line.startswith("{"):
            try:
                result.update(json.loads(line))
            except json.JSONDecodeError:
                pass
    result["wall_seconds"] = wall
    if timed_out:
        if result.get("status") != "ok":  # a cap after the measurement was reported keeps the measurement
            result.update(status="timeout", seconds=cap)
            if hwm is not None:
                result["peak_rss_mb"] = hwm
        return result
    if returncode != 0 and result.get("status") != "ok":
        text = err.strip()
        memory = any(m in text for m in MEMORY_MARKERS) or (memory_capped and returncode in (-6, -9, -11))
        tail = (text.splitlines() or [f"exit status {returncode}"])[-1]
        result.update(status="memory" if memory else "error", error=tail[:200], returncode=returncode)
        return result
    if "status" not in result and returncode == 0 and len(result) > 1:
        result["status"] = "ok"  # a child that reported a result without a status and exited cleanly
    if "status" not in result:
        result.update(status="error", error=((err.strip().splitlines() or ["no result reported"])[-1])[:200])
    return result


def machine_line(m: dict) -> str:
    """One line naming what a results file was measured on (the fields of :func:`machine_info`)."""
    versions = ", ".join(f"{k} {v}" for k, v in m.get("versions", {}).items() if v)
    return (f"symsup {m.get('git')}, {m.get('cpu')}, {m.get('cores')} cores shared with other jobs, load average "
            f"{m.get('load_average_at_start')} at the start; Python {m.get('python')}, {versions}; saturation "
            f"kernel {m.get('saturation_kernel', '?')}")


class Ladder:
    """Which tools still run on a family: a tool that fails a size is stopped for the larger sizes."""

    def __init__(self) -> None:
        self.stopped: dict[str, str] = {}

    def runs(self, tool: str) -> bool:
        return tool not in self.stopped

    def record(self, tool: str, status: str, size: Any) -> None:
        if status != "ok" and tool not in self.stopped:
            self.stopped[tool] = f"{status} at {size}"


def machine_info(modules: tuple[str, ...] = ("dd", "faudes", "pitct", "numpy", "jax", "matplotlib", "lark")) -> dict:
    """Cores, memory, load and package versions of this machine."""
    from importlib import metadata
    info: dict[str, Any] = {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                            "cores": os.cpu_count(), "python": platform.python_version()}
    try:
        with open("/proc/meminfo") as fh:
            info["memory_mb"] = int(fh.readline().split()[1]) // 1024
    except OSError:
        pass
    try:
        with open("/proc/cpuinfo") as fh:
            names = [ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")]
        if names:
            info["cpu"] = names[0]
    except OSError:
        pass
    try:
        info["load_average_at_start"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    try:
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        head = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--", "symsup"], capture_output=True,
                               text=True)
        info["git"] = head.stdout.strip() + (" (symsup/ has uncommitted changes)" if dirty.stdout.strip() else "")
    except OSError:
        pass
    versions = {}
    for m in modules:
        try:
            versions[m] = metadata.version(m)
        except metadata.PackageNotFoundError:
            versions[m] = None
    info["versions"] = versions
    try:  # whether symbolic saturation ran in the C kernel (symsup/symbolic/_saturation.c) or in Python
        from symsup.symbolic.saturation import NATIVE
        info["saturation_kernel"] = "native" if NATIVE is not None else "python"
    except ImportError:
        pass
    return info
