"""The demo of the transport scenario: N robots pushing an object, rolled out unsupervised and supervised (the
same seeds and policy), its physical failures counted and attributed to the specifications, plotted.

Stages: the supervisor (synthesized, read from the cache or given) and its tables, the policy's closed-loop guide,
the closed loop's two compiled programs (kept in the user cache), then both arms in segments behind a progress
bar (:func:`jaxsim.scenarios.demo.roll_arms`). The summary has the fingers demo's keys
(:func:`jaxsim.scenarios.demo.compare`) and ``max_turn_rad`` (the object's largest heading error per arm); it is
written to ``json_path`` atomically. Plots: the object's heading error over time and (``gif``) an animated top
view (:mod:`jaxsim.transport.drawing`).
"""
from __future__ import annotations

import os
import time
from typing import Any

import jax
import numpy as np

from jaxsim.cache import cache_dir
from jaxsim.scenarios.demo import compare, consequence_cell, guide_bytes, machine, roll_arms, segment_count, \
    write_json
from jaxsim.transport.sim import KINDS
from symsup.supervisor import Supervisor


def run_demo(robots: int = 4, n_envs: int = 1024, steps: int = 400, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None, segments: int = 8, gif: bool = True,
             cache: str | None = None) -> dict[str, Any]:
    """Build the transport for ``robots`` robots (3 … 6; under ``supervisor``, one of its model; None: the
    scenario's), roll out both arms; returns the summary (module docstring). Arguments as
    :func:`jaxsim.fixture.demo.run_demo`'s."""
    if n_envs < 1 or steps < 1 or segments < 1:
        raise ValueError(f"n_envs ({n_envs}), steps ({steps}) and segments ({segments}) must be positive")
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from jaxsim import rollout
    from jaxsim.des import table_bytes
    from jaxsim.transport.env import Outcome, frame
    from jaxsim.transport.model import Params
    from jaxsim.transport.scenario import transport

    Params(robots=robots)                                      # 3 … 6 robots, else ValueError before any work
    wall = time.perf_counter()
    segments = segment_count(steps, segments)
    cache = cache_dir() if cache is None else cache or None
    console, out = Console(quiet=quiet, stderr=True), Console(quiet=quiet)
    n_sim = rollout.padded_batch(n_envs, len(jax.devices()))
    summary: dict[str, Any] = {"scenario": "transport", "agents": robots, "robots": robots, "n_envs": n_envs,
                               "simulated_envs": n_sim, "steps": steps, "segments": segments, "seed": seed,
                               "epsilon": epsilon, "machine": machine()}
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
               TimeElapsedColumn())
    with Progress(*columns, console=console, transient=True) as prog:
        stage = prog.add_task("1/4 synthesizing supC (symbolic; cached after the first run)" if supervisor is None
                              else "1/4 compiling the supervisor to tables", total=None)
        t0 = time.perf_counter()
        env = transport(robots, supervisor=supervisor, cache=cache or "")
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
        runs, info = roll_arms(env, env.tables, policy, keys, steps, segments, Outcome.of, n_envs, prog, stage,
                               trace_fn=frame, cache=cache or "")
    summary.update(info)
    summary.update(compare(runs, n_envs, steps, env.components.names))
    summary["max_turn_rad"] = {label: float(runs[label].outcome.turn.max()) for label in runs}
    for t in results_tables(summary):
        out.print(t)
    out.print(f"{summary['env_steps_per_second']:,.0f} supervised env-steps/s on {n_envs} envs; compile "
              f"{summary['compile_seconds']:.1f} s")
    if plot_dir:
        summary["plots"] = [_plot(plot_dir, runs, float(env.dt), env.params.lost_angle)]
        if gif:
            from jaxsim.transport.drawing import gif as draw_gif
            summary["plots"].append(draw_gif(plot_dir, runs, env.event_names, env.channels, env.params,
                                             float(env.dt)))
        for path in summary["plots"]:
            console.print(f"wrote {path}", highlight=False, markup=False, soft_wrap=True)
    summary["wall_seconds"] = time.perf_counter() - wall
    if json_path:
        write_json(json_path, summary)
        console.print(f"summary written to {json_path}", highlight=False, markup=False, soft_wrap=True)
    return summary


def results_tables(summary: dict[str, Any]) -> list:
    """Supervised vs unsupervised, and per specification (violations and the failures within K steps)."""
    from rich.table import Table

    n = summary["n_envs"]
    table = Table(title=f"transport, {summary['robots']} robots: supervised vs unsupervised ({n} envs, same "
                        "seeds, same policy)")
    for col in ("", "supervised", "unsupervised"):
        table.add_column(col, justify="left" if not col else "right")
    table.add_row("violations", str(summary["supervised_violations"]), str(summary["unsupervised_violations"]))
    table.add_row("model mismatches", str(summary["model_mismatches"]), str(summary["unsupervised_model_mismatches"]))
    table.add_row("envs with a physical failure", f"{summary['envs_failed']} ({summary['envs_failed'] / n:.1%})",
                  f"{summary['unsupervised_envs_failed']} ({summary['unsupervised_envs_failed'] / n:.1%})")
    for kind in KINDS:
        table.add_row(f"  failures: {kind.replace('_', ' ')}", str(summary["physical_failures"][kind]),
                      str(summary["unsupervised_physical_failures"][kind]))
    table.add_row("object at its goal", f"{summary['success_rate']:.1%}", f"{summary['unsupervised_success_rate']:.1%}")
    table.add_row("largest heading error (rad)", f"{summary['max_turn_rad']['supervised']:.2f}",
                  f"{summary['max_turn_rad']['unsupervised']:.2f}")
    k = summary["failure_window"]
    specs = Table(title=f"per specification: unsupervised violations and the failures within K = {k} steps")
    for col in ("specification", "violations", "envs", f"failures within {k} steps (envs)", "supervised"):
        specs.add_column(col, justify="left" if col == "specification" else "right")
    for name, row in summary["per_spec"].items():
        specs.add_row(name, str(row["unsupervised_violations"]), str(row["unsupervised_envs_violating"]),
                      consequence_cell(row),
                      f"{row['supervised_violations']} viol., {row['supervised_failures_within_k']} fail.")
    return [table, specs]


def _plot(plot_dir: str, runs, dt: float, lost_angle: float) -> str:
    """The object's heading error over time, eight environments of each arm, with the bound of a lost object."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(plot_dir, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    for ax, label in zip(axes, ("supervised", "unsupervised")):
        fr = runs[label].frames
        turn = np.abs(np.asarray(fr.q[..., 2]))
        t = np.arange(turn.shape[1]) * dt
        for k in range(min(8, turn.shape[0])):
            ax.plot(t, turn[k], lw=1)
            hit = np.asarray(fr.failed[k]).any(axis=-1)
            ax.scatter(t[hit], turn[k][hit], marker="X", color="black", s=30, zorder=3,
                       label="physical failure" if k == 0 else None)
        ax.axhline(lost_angle, ls="--", color="k", lw=0.8, label="lost")
        ax.set_title(f"object heading error, {label}")
        ax.set_xlabel("time [s]")
    axes[0].set_ylabel("|θ| [rad]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(plot_dir, "transport_heading.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
