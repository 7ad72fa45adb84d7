"""The demo behind ``symsup demo``: synthesize the seed's supervisor, roll out supervised and unsupervised, plot.

:func:`run_demo` takes a supervisor of the four-agent manipulation model — any
:class:`~symsup.supervisor.Supervisor`: either engine, from the ``.gen`` problem or the CIF model; its DES
components (:func:`jaxsim.des.des_components`) are the model's automata — or synthesizes one for
:func:`symsup.examples.manipulation.manipulation_problem` with the symbolic engine. It compiles it to lookup
tables, rolls out ``n_envs`` environments with the same seeds twice (supervised, and with the policy choosing
among plant-enabled commands only) and returns a summary; plots go to
``plot_dir``, the summary to ``json_path``.
"""
from __future__ import annotations

import json
import os
import time
from typing import Any

import jax
import numpy as np

from symsup.supervisor import Supervisor


def run_demo(n_envs: int = 256, steps: int = 400, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None) -> dict[str, Any]:
    """Synthesize (unless ``supervisor`` is given: one for the four-agent model, any engine and input form),
    compile, roll out supervised and unsupervised; returns the summary dict.

    ``epsilon``: probability per step that the policy acts at random (among the commands it may issue) instead
    of following the scripted task; the random part is what an unsupervised loop lets violate the specification.
    """
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
    from rich.table import Table

    from jaxsim.des import compile_supervisor, des_components, table_bytes
    from jaxsim.manipulation import rollout
    from jaxsim.manipulation.env import ManipulationEnv
    from symsup import synthesize
    from symsup.examples.manipulation import manipulation_problem

    console = Console(quiet=quiet, stderr=True)
    summary: dict[str, Any] = {"n_envs": n_envs, "steps": steps, "seed": seed, "epsilon": epsilon}
    results = {}
    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(), console=console,
                  transient=True) as prog:
        task = prog.add_task("synthesizing supC (symbolic)" if supervisor is None else "compiling the supervisor")
        t0 = time.perf_counter()
        sup = synthesize(manipulation_problem(4)) if supervisor is None else supervisor
        comps = des_components(sup.model, sup)
        tables = compile_supervisor(sup, components=comps)
        bridge = rollout.make_bridge(comps, tables)
        summary.update(controlled_states=int(sup.controlled_states), synthesis_seconds=time.perf_counter() - t0,
                       table_bytes=table_bytes(tables), table_form=type(tables.psi).__name__)
        env = ManipulationEnv()
        keys = jax.random.split(jax.random.PRNGKey(seed), n_envs)
        for supervised in (True, False):
            label = "supervised" if supervised else "unsupervised"
            prog.update(task, description=f"compiling + rolling out {n_envs} envs × {steps} steps ({label})")
            t0 = time.perf_counter()
            m, tr = rollout.run(env, tables, bridge, keys, steps, supervised=supervised, epsilon=epsilon,
                                trace=True)
            jax.block_until_ready(m)
            first = time.perf_counter() - t0
            results[label] = (jax.tree_util.tree_map(np.asarray, m), tuple(np.asarray(x) for x in tr), first)
        prog.update(task, description="timing a second supervised rollout (compiled)")
        t0 = time.perf_counter()
        jax.block_until_ready(rollout.run(env, tables, bridge, keys, steps, supervised=True, epsilon=epsilon,
                                          trace=True))
        summary["env_steps_per_second"] = n_envs * steps / (time.perf_counter() - t0)

    ms, mu = results["supervised"][0], results["unsupervised"][0]
    summary.update(
        supervised_violations=int(ms.violations.sum()), unsupervised_violations=int(mu.violations.sum()),
        supervised_envs_violating=int((ms.violations > 0).sum()),
        unsupervised_envs_violating=int((mu.violations > 0).sum()),
        success_rate=float(ms.reached.mean()), unsupervised_success_rate=float(mu.reached.mean()),
        model_mismatches=int(ms.mismatches.sum()), unsupervised_model_mismatches=int(mu.mismatches.sum()),
        blocked=int(ms.blocked.sum()), unsupervised_blocked=int(mu.blocked.sum()),
        completed_rate=float((ms.steps > 0).mean()), first_run_seconds=results["supervised"][2],
        device=str(jax.devices()[0].platform), devices=len(jax.devices()))
    table = Table(title="manipulation demo: supervised vs unsupervised (same seeds)")
    for col in ("", "supervised", "unsupervised"):
        table.add_column(col)
    for name, key in (("violations", "violations"), ("envs with a violation", "envs_violating"),
                      ("model mismatches", "model_mismatches"), ("blocked envs", "blocked")):
        table.add_row(name, str(summary[f"supervised_{key}" if key in ("violations", "envs_violating") else key]),
                      str(summary[f"unsupervised_{key}"]))
    table.add_row("orientation reached", f"{summary['success_rate']:.1%}",
                  f"{summary['unsupervised_success_rate']:.1%}")
    console.print(table)
    console.print(f"{summary['env_steps_per_second']:,.0f} supervised env-steps/s on {n_envs} envs")
    if plot_dir:
        summary["plots"] = _plots(plot_dir, comps.events, results, env.params.goal_angle, env.dt)
    if json_path:
        with open(json_path, "w") as f:
            json.dump(summary, f, indent=2)
    return summary


def _plots(plot_dir: str, names: tuple[str, ...], results, goal: float, dt: float) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jaxsim.manipulation.detect import CHANNELS

    os.makedirs(plot_dir, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    marks = {"rotate": ("^", "tab:green"), "relocate_": ("s", "tab:blue"), "adjust_grasp": ("D", "tab:orange"),
             "unstable_contact": ("x", "tab:red"), "no_force_closure": ("v", "tab:purple"),
             "reoriented": ("*", "gold")}
    for ax, label in zip(axes, ("supervised", "unsupervised")):
        _, (theta, ev, det), _ = results[label]
        t = np.arange(theta.shape[1]) * float(dt)
        for k in range(min(6, theta.shape[0])):
            ax.plot(t, theta[k], lw=1)
            bits = np.unpackbits(det[k], axis=-1, bitorder="little")[:, :len(CHANNELS)]
            for key, (mk, col) in marks.items():
                hit = np.array([(ev[k, s] >= 0 and names[ev[k, s]].startswith(key)) or
                                any(bits[s, c] and CHANNELS[c].startswith(key) for c in range(len(CHANNELS)))
                                for s in range(theta.shape[1])])
                ax.scatter(t[hit], theta[k][hit], marker=mk, color=col, s=18, zorder=3,
                           label=key if k == 0 else None)
        ax.axhline(goal, ls="--", color="k", lw=0.8)
        ax.set_title(f"object orientation, {label} (6 envs)")
        ax.set_xlabel("time [s]")
    axes[0].set_ylabel("θ [rad]")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    p1 = os.path.join(plot_dir, "manipulation_orientation.png")
    fig.savefig(p1, dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    labels = ("supervised", "unsupervised")
    viol = [float((results[x][0].violations > 0).mean()) for x in labels]
    succ = [float(results[x][0].reached.mean()) for x in labels]
    mism = [float((results[x][0].mismatches > 0).mean()) for x in labels]
    xs = np.arange(2)
    for off, vals, name in ((-0.25, viol, "envs violating a spec"), (0.0, succ, "orientation reached"),
                            (0.25, mism, "envs with a model mismatch")):
        ax.bar(xs + off, vals, width=0.25, label=name)
    ax.set_xticks(xs, labels)
    ax.set_ylim(0, 1)
    ax.set_ylabel("fraction of environments")
    ax.legend(fontsize=8)
    fig.tight_layout()
    p2 = os.path.join(plot_dir, "manipulation_rates.png")
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return [p1, p2]
