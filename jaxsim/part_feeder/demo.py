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
from typing import Any

import numpy as np

from jaxsim.part_feeder.sim import KINDS
from jaxsim.scenarios.demo import DemoSpec, run_scenario_demo
from symsup.supervisor import Supervisor


def _make(fences: int, supervisor=None, cache=None):
    from jaxsim.part_feeder.scenario import part_feeder
    return part_feeder(fences, supervisor=supervisor, cache=cache)


def _check(fences: int) -> None:
    from jaxsim.part_feeder.model import Params
    Params(fences=fences)                                      # 1 … 4 fences, else ValueError


def _outcome(totals, n=None):
    from jaxsim.part_feeder.env import Outcome
    return Outcome.of(totals, n)


def _frame(state):
    from jaxsim.part_feeder.env import frame
    return frame(state)


def _arm_extras(outcome) -> dict[str, Any]:
    return {"left_rate": float(outcome.left.mean()), "max_exit_error_rad": float(outcome.exit_error.max())}


def _rows(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    return [("parts out at all", f"{summary['left_rate']['supervised']:.1%}",
             f"{summary['left_rate']['unsupervised']:.1%}"),
            ("largest exit orientation error (rad)", f"{summary['max_exit_error_rad']['supervised']:.2f}",
             f"{summary['max_exit_error_rad']['unsupervised']:.2f}")]


def _figures(plot_dir: str, runs, env, gif: bool) -> list[str]:
    paths = [_plot(plot_dir, runs, env.params.exit_tol)]
    if gif:
        from jaxsim.part_feeder.drawing import gif as draw_gif
        paths.append(draw_gif(plot_dir, runs, env.event_names, env.channels, env.params, float(env.dt)))
    return paths


SPEC = DemoSpec(name="part_feeder", size="fences", title="part feeder, {n} fences", agents=lambda n: n,
                make=_make, check=_check, outcome=_outcome, frame=_frame, kinds=KINDS,
                task="parts out in the target orientation", arm_extras=_arm_extras, rows=_rows, figures=_figures)
"""The part feeder's part of :func:`jaxsim.scenarios.demo.run_scenario_demo`."""


def run_demo(fences: int = 2, n_envs: int = 1024, steps: int = 500, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None, segments: int = 8, gif: bool = True,
             cache: str | None = None) -> dict[str, Any]:
    """The part feeder's demo for ``fences`` fences (module docstring); arguments as
    :func:`jaxsim.scenarios.demo.run_scenario_demo`'s."""
    return run_scenario_demo(SPEC, fences, n_envs, steps, seed, json_path, plot_dir, epsilon, quiet, supervisor,
                             segments, gif, cache)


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
