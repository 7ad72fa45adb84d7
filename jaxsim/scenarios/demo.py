"""What every scenario's demo shares: the two arms rolled out (unsupervised and supervised, the same seeds and
policy) behind a progress bar, their comparison per specification, the run's machine record and the summary's
atomic write. The scenarios' demos (:mod:`jaxsim.manipulation.demo`, :mod:`jaxsim.fixture.demo`) add their
tables, plots and drawings.
"""
from __future__ import annotations

import dataclasses
import json
import os
import platform
import subprocess
import time
from typing import Any
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from symsup.io.atomic import write_text_atomic


def per_spec(supervised, unsupervised, order: tuple[str, ...]) -> dict[str, dict[str, Any]]:
    """Per specification (in the model's ``order``; outcomes: :class:`jaxsim.manipulation.brax_env.Outcome` or
    anything with its ``spec_violations`` and ``failed_after``, name → int[n]): its violations and the
    environments violating it in both runs, the physical failures that followed one of its violations within K
    steps (both runs; unsupervised also the environments with one) and ``physical_consequence``: true when an
    unsupervised failure followed a violation of it within K, false when the unsupervised run violated it but no
    failure followed (no measured consequence), None when the unsupervised run never violated it."""
    out = {}
    for name in (n for n in order if n in supervised.spec_violations):
        su, un = supervised.spec_violations[name], unsupervised.spec_violations[name]
        fs = np.asarray(supervised.failed_after.get(name, np.zeros_like(su)))
        fu = np.asarray(unsupervised.failed_after.get(name, np.zeros_like(un)))
        violated, followed = int((un > 0).sum()), int(fu.sum())
        out[name] = {"supervised_violations": int(su.sum()), "supervised_envs_violating": int((su > 0).sum()),
                     "unsupervised_violations": int(un.sum()), "unsupervised_envs_violating": violated,
                     "unsupervised_failures_within_k": followed,
                     "unsupervised_envs_failed_within_k": int((fu > 0).sum()),
                     "supervised_failures_within_k": int(fs.sum()),
                     "physical_consequence": (followed > 0) if violated else None}
    return out


def failure_summary(outcome) -> tuple[int, dict[str, int]]:
    """The environments with at least one physical failure and the failures of each kind (totals over the
    environments) of an outcome (``failures``: kind → int[n], in the scenario's order)."""
    counts = {k: np.asarray(v) for k, v in outcome.failures.items()}
    n = len(next(iter(counts.values())))
    return int((sum(counts.values(), np.zeros(n, np.int64)) > 0).sum()), {k: int(v.sum()) for k, v in counts.items()}


def consequence_cell(row: dict[str, Any]) -> str:
    """The per-specification table's "failures within K steps (envs)" cell of a :func:`per_spec` row."""
    numbers = f"{row['unsupervised_failures_within_k']} ({row['unsupervised_envs_failed_within_k']})"
    if row["physical_consequence"] is None:
        return f"{numbers}, not violated"
    return numbers if row["physical_consequence"] else f"{numbers}, none measured"


def guide_bytes(policy) -> int:
    """Bytes of the policy's closed-loop guide (0: no guide, the closed loop too large to list)."""
    from jaxsim.des import table_bytes

    return 0 if policy.guide is None else table_bytes(policy.guide)


def segment_count(steps: int, most: int) -> int:
    """The number of rollout segments: the largest divisor of ``steps`` that is at most ``most``."""
    return max(d for d in range(1, max(1, min(most, steps)) + 1) if steps % d == 0)


def write_json(path: str, summary: dict[str, Any]) -> None:
    """Write ``summary`` to ``path`` atomically (readers see the old file or the whole new one)."""
    write_text_atomic(path, json.dumps(summary, indent=2, default=str) + "\n")


def machine() -> dict[str, Any]:
    """Commit, package versions, CPU model, cores and load average of this run."""
    from importlib import metadata

    info: dict[str, Any] = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                            "load_average": [round(x, 2) for x in os.getloadavg()], "python": platform.python_version()}
    try:
        with open("/proc/cpuinfo") as fh:
            info["cpu"] = next(ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    git = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    info["commit"] = git.stdout.strip() or None
    versions = {}
    for m in ("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax"):
        try:
            versions[m] = metadata.version(m)
        except metadata.PackageNotFoundError:
            versions[m] = None
    info["versions"] = versions
    return info


@dataclasses.dataclass(frozen=True)
class Run:
    """One arm of the demo: its outcome (the padding dropped), frames (numpy, env × step) and rollout seconds."""

    outcome: Any
    frames: Any
    seconds: float


ARMS = ("unsupervised", "supervised")


def roll_arms(env, tables, policy, keys: jax.Array, steps: int, segments: int, outcome_of: Callable[[Any], Any],
              n_envs: int, prog, stage, trace_fn: Callable | None = None, cache: str = "",
              chunk: int | None = None) -> tuple[dict[str, Run], dict]:
    """Compile the closed loop's two programs once (:func:`jaxsim.rollout.programs`, kept in ``cache``) and roll
    out both arms of :class:`jaxsim.shield.SupervisorWrapper` over ``env`` with ``tables`` in ``segments``
    pieces of ``steps // segments``, advancing a bar of the rich ``prog`` per piece; returns the arms (outcomes
    ``outcome_of(totals, n_envs)``: the padding dropped) and the summary's ``compile_seconds`` and
    ``programs_loaded``; ``chunk``: the vmapped chunk (None: :data:`jaxsim.rollout.CHUNK`)."""
    from jaxsim import rollout
    from jaxsim.shield import SupervisorWrapper

    seg = steps // segments
    wrapped = {label: SupervisorWrapper(env, tables, shielded=label == "supervised") for label in ARMS}
    t0 = time.perf_counter()
    progs = rollout.programs(wrapped["supervised"], policy, keys, seg, trace_fn=trace_fn, cache=cache,
                             chunk=rollout.CHUNK if chunk is None else chunk)
    info = {"compile_seconds": time.perf_counter() - t0, "programs_loaded": list(progs.loaded)}
    prog.remove_task(stage)
    runs = {}
    for label in ARMS:
        bar = prog.add_task(f"4/4 rolling out, {label}", total=segments)
        t0 = time.perf_counter()
        carry = progs.start(wrapped[label], policy, keys)
        placed, placed_policy = progs.place(wrapped[label], policy)
        pieces = []
        for k in range(segments):
            carry, fr = progs.segment(placed, placed_policy, carry, jnp.int32(k * seg))
            pieces.append(fr)
            jax.block_until_ready(carry)
            prog.advance(bar)
        seconds = time.perf_counter() - t0
        frames = (None if trace_fn is None else
                  jax.tree_util.tree_map(lambda *x: np.concatenate([np.asarray(a)[:n_envs] for a in x], axis=1),
                                         *pieces))
        runs[label] = Run(outcome_of(carry.totals, n_envs), frames, seconds)
        prog.remove_task(bar)
    return runs, info


def compare(runs: dict[str, Run], n_envs: int, steps: int, order: tuple[str, ...]) -> dict[str, Any]:
    """The summary keys both arms give (violations, failures, success, mismatches, throughput, per
    specification); outcomes with ``violations``, ``mismatches``, ``detections``, ``resynced``, ``blocked``,
    ``reached``, ``steps``, ``guided``, ``failures``, ``spec_violations``, ``failed_after``."""
    ms, mu = runs["supervised"].outcome, runs["unsupervised"].outcome
    rate = lambda m: float(m.mismatches.sum() / max(int(m.detections.sum()), 1))  # noqa: E731
    failed_s, kinds_s = failure_summary(ms)
    failed_u, kinds_u = failure_summary(mu)
    return dict(
        env_steps_per_second=n_envs * steps / runs["supervised"].seconds,
        unsupervised_env_steps_per_second=n_envs * steps / runs["unsupervised"].seconds,
        supervised_violations=int(ms.violations.sum()), unsupervised_violations=int(mu.violations.sum()),
        supervised_envs_violating=int((ms.violations > 0).sum()),
        unsupervised_envs_violating=int((mu.violations > 0).sum()),
        envs_failed=failed_s, unsupervised_envs_failed=failed_u,
        physical_failures=kinds_s, unsupervised_physical_failures=kinds_u,
        success_rate=float(ms.reached.mean()), unsupervised_success_rate=float(mu.reached.mean()),
        model_mismatches=int(ms.mismatches.sum()), unsupervised_model_mismatches=int(mu.mismatches.sum()),
        detections=int(ms.detections.sum()), unsupervised_detections=int(mu.detections.sum()),
        mismatch_rate=rate(ms), unsupervised_mismatch_rate=rate(mu),
        resynchronised=int(ms.resynced.sum()), unsupervised_resynchronised=int(mu.resynced.sum()),
        guided_commands=int(ms.guided.sum()), supervised_env_steps=n_envs * steps,
        blocked=int(ms.blocked.sum()), unsupervised_blocked=int(mu.blocked.sum()),
        completed_rate=float((ms.steps > 0).mean()), unsupervised_completed_rate=float((mu.steps > 0).mean()),
        device=str(jax.devices()[0].platform), devices=len(jax.devices()),
        per_spec=per_spec(ms, mu, order))


@dataclasses.dataclass(frozen=True)
class DemoSpec:
    """What a scenario's demo adds to :func:`run_scenario_demo`: its ``name`` and size option ``size`` (the
    summary's agents from ``agents``), ``make(n, supervisor=, cache=)`` (the environment; raising ``ValueError``
    for a size the scene does not simulate before any work: ``check(n)``), its outcome (``outcome``, e.g.
    ``Outcome.of``), a rollout's per-step record (``frame``), its failure kinds, the task's name in the tables, its
    own measures of an arm (``arm_extras(outcome) -> {key: number}``; the summary's ``key`` maps each arm to its
    value) and table rows (``rows(summary) -> [(label, sup, unsup)]``), and its figures
    (``figures(plot_dir, runs, env, gif) -> [paths]``); ``chunk(n)``: the vmapped chunk the rollout runs in, where
    the scene needs a smaller one than :data:`jaxsim.rollout.CHUNK` (None: the default); ``keep_programs``: keep
    the compiled rollout programs in the user cache (:func:`jaxsim.rollout.programs`)."""

    name: str
    size: str
    title: str
    agents: Callable[[int], int]
    make: Callable[..., Any]
    check: Callable[[int], Any]
    outcome: Callable[..., Any]
    frame: Callable[..., Any]
    kinds: tuple[str, ...]
    task: str
    arm_extras: Callable[[Any], dict[str, Any]]
    rows: Callable[[dict[str, Any]], list[tuple[str, str, str]]]
    figures: Callable[..., list[str]]
    chunk: Callable[[int], int] | None = None
    keep_programs: bool = True


def run_scenario_demo(spec: DemoSpec, size: int, n_envs: int, steps: int, seed: int = 0,
                      json_path: str | None = None, plot_dir: str | None = "docs/figures", epsilon: float = 0.3,
                      quiet: bool = False, supervisor=None, segments: int = 8, gif: bool = True,
                      cache: str | None = None) -> dict[str, Any]:
    """A scenario's demo: build its environment for ``size`` (under ``supervisor``, one of its model; None: the
    scenario's, synthesized or read from the cache), the policy's closed-loop guide and the two compiled programs
    (kept in the user cache), roll out both arms in segments behind a progress bar (:func:`roll_arms`), print the
    tables, draw the figures, write the summary (:func:`compare`'s keys and the scenario's extras) to
    ``json_path`` atomically. Arguments as :func:`jaxsim.manipulation.demo.run_demo`'s."""
    if n_envs < 1 or steps < 1 or segments < 1:
        raise ValueError(f"n_envs ({n_envs}), steps ({steps}) and segments ({segments}) must be positive")
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from jaxsim import rollout
    from jaxsim.cache import cache_dir
    from jaxsim.des import table_bytes

    spec.check(size)                                   # a size the scene does not simulate: before any work
    wall = time.perf_counter()
    segments = segment_count(steps, segments)
    cache = cache_dir() if cache is None else cache or None
    console, out = Console(quiet=quiet, stderr=True), Console(quiet=quiet)
    n_sim = rollout.padded_batch(n_envs, len(jax.devices()))
    summary: dict[str, Any] = {"scenario": spec.name, "agents": spec.agents(size), spec.size: size,
                               "n_envs": n_envs, "simulated_envs": n_sim, "steps": steps, "segments": segments,
                               "seed": seed, "epsilon": epsilon, "machine": machine()}
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
               TimeElapsedColumn())
    with Progress(*columns, console=console, transient=True) as prog:
        stage = prog.add_task("1/4 synthesizing supC (symbolic; cached after the first run)" if supervisor is None
                              else "1/4 compiling the supervisor to tables", total=None)
        t0 = time.perf_counter()
        env = spec.make(size, supervisor=supervisor, cache=cache or "")
        if supervisor is None:
            summary["synthesis_seconds"] = time.perf_counter() - t0
            t0 = time.perf_counter()
        prog.update(stage, description="2/4 closed-loop paths of the supervisor (the policy's guide)")
        policy = env.policy(epsilon=epsilon, cache_dir=cache and os.path.join(cache, "guides"))
        summary.update(controlled_states=int(env.synthesis["controlled_states"]),
                       tables_seconds=time.perf_counter() - t0, table_bytes=table_bytes(env.tables),
                       guide_bytes=guide_bytes(policy), table_form=type(env.tables.psi).__name__,
                       failure_window=int(env.failure_window))
        keys = jax.random.split(jax.random.PRNGKey(seed), n_sim)
        prog.update(stage, description=f"3/4 compiling the rollout ({n_sim} envs, both runs)")
        runs, info = roll_arms(env, env.tables, policy, keys, steps, segments, spec.outcome, n_envs, prog, stage,
                               trace_fn=spec.frame, cache=(cache or "") if spec.keep_programs else "",
                               chunk=None if spec.chunk is None else spec.chunk(size))
    summary.update(info)
    summary.update(compare(runs, n_envs, steps, env.components.names))
    for label, run in runs.items():
        for key, value in spec.arm_extras(run.outcome).items():
            summary.setdefault(key, {})[label] = value
    for t in results_tables(spec, summary):
        out.print(t)
    out.print(f"{summary['env_steps_per_second']:,.0f} supervised env-steps/s on {n_envs} envs; compile "
              f"{summary['compile_seconds']:.1f} s")
    if plot_dir:
        summary["plots"] = spec.figures(plot_dir, runs, env, gif)
        for path in summary["plots"]:
            console.print(f"wrote {path}", highlight=False, markup=False, soft_wrap=True)
    summary["wall_seconds"] = time.perf_counter() - wall
    if json_path:
        write_json(json_path, summary)
        console.print(f"summary written to {json_path}", highlight=False, markup=False, soft_wrap=True)
    return summary


def results_tables(spec: DemoSpec, summary: dict[str, Any]) -> list:
    """Supervised vs unsupervised (violations, mismatches, physical failures by kind, the task, the scenario's
    rows), and per specification (violations and the failures within K steps)."""
    from rich.table import Table

    n = summary["n_envs"]
    table = Table(title=f"{spec.title.format(n=summary[spec.size])}: supervised vs unsupervised ({n} envs, same "
                        "seeds, same policy)")
    for col in ("", "supervised", "unsupervised"):
        table.add_column(col, justify="left" if not col else "right")
    table.add_row("violations", str(summary["supervised_violations"]), str(summary["unsupervised_violations"]))
    table.add_row("model mismatches", str(summary["model_mismatches"]), str(summary["unsupervised_model_mismatches"]))
    table.add_row("envs with a physical failure", f"{summary['envs_failed']} ({summary['envs_failed'] / n:.1%})",
                  f"{summary['unsupervised_envs_failed']} ({summary['unsupervised_envs_failed'] / n:.1%})")
    for kind in spec.kinds:
        table.add_row(f"  failures: {kind.replace('_', ' ')}", str(summary["physical_failures"][kind]),
                      str(summary["unsupervised_physical_failures"][kind]))
    table.add_row(spec.task, f"{summary['success_rate']:.1%}", f"{summary['unsupervised_success_rate']:.1%}")
    for row in spec.rows(summary):
        table.add_row(*row)
    k = summary["failure_window"]
    specs = Table(title=f"per specification: unsupervised violations and the failures within K = {k} steps")
    for col in ("specification", "violations", "envs", f"failures within {k} steps (envs)", "supervised"):
        specs.add_column(col, justify="left" if col == "specification" else "right")
    for name, row in summary["per_spec"].items():
        specs.add_row(name, str(row["unsupervised_violations"]), str(row["unsupervised_envs_violating"]),
                      consequence_cell(row),
                      f"{row['supervised_violations']} viol., {row['supervised_failures_within_k']} fail.")
    return [table, specs]
