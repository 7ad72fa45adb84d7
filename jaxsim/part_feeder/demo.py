"""The part feeder's demo: the feeder rolled out unsupervised and supervised (the same seeds and policy), its
physical failures counted and attributed to the specifications, plotted.

Stages: the supervisor (synthesized, read from the cache or given) and its tables, the policy's closed-loop guide,
the closed loop's two compiled programs (kept in the user cache), then both arms in segments behind a progress
bar (:func:`jaxsim.scenarios.demo.roll_arms`). The summary has the fingers demo's keys
(:func:`jaxsim.scenarios.demo.compare`), ``left_rate`` (the parts that passed the last fence at all) and
``max_exit_error_rad`` (the largest orientation error of a part as it left); it is written to ``json_path``
atomically. Plots: the parts' orientation errors as they left and (``gif``) an animated top view
(:mod:`jaxsim.part_feeder.drawing`).
"""
from __future__ import annotations

import os
import time
from typing import Any

import jax
import numpy as np

from jaxsim.cache import cache_dir
from jaxsim.part_feeder.sim import KINDS
from jaxsim.scenarios.demo import compare, consequence_cell, guide_bytes, machine, roll_arms, segment_count, \
    write_json
from symsup.supervisor import Supervisor


def run_demo(fences: int = 2, n_envs: int = 1024, steps: int = 500, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None, segments: int = 8, gif: bool = True,
             cache: str | None = None) -> dict[str, Any]:
    """Build the part feeder for ``fences`` fences (under ``supervisor``, one of its model; None: the
    scenario's), roll out both arms; returns the summary (module docstring). Arguments as
    :func:`jaxsim.manipulation.demo.run_demo`'s."""
    if n_envs < 1 or steps < 1 or segments < 1:
        raise ValueError(f"n_envs ({n_envs}), steps ({steps}) and segments ({segments}) must be positive")
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from jaxsim import rollout
    from jaxsim.des import table_bytes
    from jaxsim.part_feeder.env import Outcome, frame
    from jaxsim.part_feeder.model import Params
    from jaxsim.part_feeder.scenario import part_feeder

    Params(fences=fences)                                      # 1 … 4 fences, else ValueError before any work
    wall = time.perf_counter()
    segments = segment_count(steps, segments)
    cache = cache_dir() if cache is None else cache or None
    console, out = Console(quiet=quiet, stderr=True), Console(quiet=quiet)
    n_sim = rollout.padded_batch(n_envs, len(jax.devices()))
    summary: dict[str, Any] = {"scenario": "part_feeder", "agents": fences, "fences": fences, "n_envs": n_envs,
                               "simulated_envs": n_sim, "steps": steps, "segments": segments, "seed": seed,
                               "epsilon": epsilon, "machine": machine()}
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
               TimeElapsedColumn())
    with Progress(*columns, console=console, transient=True) as prog:
        stage = prog.add_task("1/4 synthesizing supC (symbolic; cached after the first run)" if supervisor is None
                              else "1/4 compiling the supervisor to tables", total=None)
        t0 = time.perf_counter()
        env = part_feeder(fences, supervisor=supervisor, cache=cache or "")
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
    summary["left_rate"] = {label: float(runs[label].outcome.left.mean()) for label in runs}
    summary["max_exit_error_rad"] = {label: float(runs[label].outcome.exit_error.max()) for label in runs}
    for t in results_tables(summary):
        out.print(t)
    out.print(f"{summary['env_steps_per_second']:,.0f} supervised env-steps/s on {n_envs} envs; compile "
              f"{summary['compile_seconds']:.1f} s")
    if plot_dir:
        summary["plots"] = [_plot(plot_dir, runs, env.params.exit_tol)]
        if gif:
            from jaxsim.part_feeder.drawing import gif as draw_gif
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
    table = Table(title=f"part feeder, {summary['fences']} fences: supervised vs unsupervised ({n} envs, same "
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
    table.add_row("parts out in the target orientation", f"{summary['success_rate']:.1%}",
                  f"{summary['unsupervised_success_rate']:.1%}")
    table.add_row("parts out at all", f"{summary['left_rate']['supervised']:.1%}",
                  f"{summary['left_rate']['unsupervised']:.1%}")
    table.add_row("largest exit orientation error (rad)", f"{summary['max_exit_error_rad']['supervised']:.2f}",
                  f"{summary['max_exit_error_rad']['unsupervised']:.2f}")
    k = summary["failure_window"]
    specs = Table(title=f"per specification: unsupervised violations and the failures within K = {k} steps")
    for col in ("specification", "violations", "envs", f"failures within {k} steps (envs)", "supervised"):
        specs.add_column(col, justify="left" if col == "specification" else "right")
    for name, row in summary["per_spec"].items():
        specs.add_row(name, str(row["unsupervised_violations"]), str(row["unsupervised_envs_violating"]),
                      consequence_cell(row),
                      f"{row['supervised_violations']} viol., {row['supervised_failures_within_k']} fail.")
    return [table, specs]


def _plot(plot_dir: str, runs, exit_tol: float) -> str:
    """The parts' orientation errors |θ mod π| as they left (histograms of both arms), with the tolerance."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(plot_dir, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.linspace(0.0, np.pi / 2, 46)
    for label, colour in (("unsupervised", "#ff7f0e"), ("supervised", "#1f77b4")):
        o = runs[label].outcome
        ax.hist(np.degrees(o.exit_error[o.left]), bins=np.degrees(bins), alpha=0.6, color=colour,
                label=f"{label} ({int(o.left.sum())} of {len(o.left)} left)")
    ax.axvline(np.degrees(exit_tol), ls="--", color="k", lw=0.8, label="target tolerance")
    ax.set_xlabel("orientation error as the part left, |θ mod π| [deg]")
    ax.set_ylabel("parts")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(plot_dir, "part_feeder_exit.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
