"""The demo of the transport scenario: N robots pushing an object, rolled out unsupervised and supervised (the
same seeds and policy), its physical failures counted and attributed to the specifications, plotted
(:func:`jaxsim.scenarios.demo.run_scenario_demo`).

The summary has the fingers demo's keys (:func:`jaxsim.scenarios.demo.compare`) and ``max_turn_rad`` (the
object's largest heading error per arm); plots: the object's heading error over time and (``gif``) an animated top
view (:mod:`jaxsim.transport.drawing`). The rollout runs in chunks of 256 environments (128 from five robots): with
larger chunks XLA:CPU's threads were seen waiting on one another for good. Its compiled programs are not kept in
the user cache: a second run that loaded them crashed (SIGSEGV) while rolling out; the cause is not found.
"""
from __future__ import annotations

import os
from typing import Any

import numpy as np

from jaxsim.scenarios.demo import DemoSpec, run_scenario_demo
from jaxsim.transport.sim import KINDS
from symsup.supervisor import Supervisor


def _make(robots: int, supervisor=None, cache=None):
    from jaxsim.transport.scenario import transport
    return transport(robots, supervisor=supervisor, cache=cache)


def _check(robots: int) -> None:
    from jaxsim.transport.model import Params
    Params(robots=robots)                                      # 3 … 6 robots, else ValueError


def _outcome(totals, n=None):
    from jaxsim.transport.env import Outcome
    return Outcome.of(totals, n)


def _frame(state):
    from jaxsim.transport.env import frame
    return frame(state)


def _arm_extras(outcome) -> dict[str, Any]:
    return {"max_turn_rad": float(outcome.turn.max())}


def _rows(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    return [("largest heading error (rad)", f"{summary['max_turn_rad']['supervised']:.2f}",
             f"{summary['max_turn_rad']['unsupervised']:.2f}")]


def _figures(plot_dir: str, runs, env, gif: bool) -> list[str]:
    paths = [_plot(plot_dir, runs, float(env.dt), env.params.lost_angle)]
    if gif:
        from jaxsim.transport.drawing import gif as draw_gif
        paths.append(draw_gif(plot_dir, runs, env.event_names, env.channels, env.params, float(env.dt)))
    return paths


def chunk(robots: int) -> int:
    """The vmapped chunk of the transport's rollouts (module docstring)."""
    return 256 if robots < 5 else 128


SPEC = DemoSpec(name="transport", size="robots", title="transport, {n} robots", agents=lambda n: n, make=_make,
                check=_check, outcome=_outcome, frame=_frame, kinds=KINDS, task="object at its goal",
                arm_extras=_arm_extras, rows=_rows, figures=_figures, chunk=chunk, keep_programs=False)
"""The transport's part of :func:`jaxsim.scenarios.demo.run_scenario_demo`."""


def run_demo(robots: int = 4, n_envs: int = 1024, steps: int = 400, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None, segments: int = 8, gif: bool = True,
             cache: str | None = None) -> dict[str, Any]:
    """The transport's demo for ``robots`` robots (module docstring); arguments as
    :func:`jaxsim.scenarios.demo.run_scenario_demo`'s."""
    return run_scenario_demo(SPEC, robots, n_envs, steps, seed, json_path, plot_dir, epsilon, quiet, supervisor,
                             segments, gif, cache)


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
