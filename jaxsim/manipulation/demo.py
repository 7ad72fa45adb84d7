"""The demo behind ``symsup demo``: synthesize the seed's supervisor, roll out unsupervised and supervised, plot.

:func:`run_demo` takes a supervisor of the four-agent manipulation model — any
:class:`~symsup.supervisor.Supervisor`: either engine, from the ``.gen`` problem or the CIF model; its DES
components (:func:`jaxsim.des.des_components`) are the model's automata — or synthesizes one for the bundled problem
with the symbolic engine. Stages: synthesis, the supervisor's lookup tables and closed-loop paths (the policy's
guide), compilation of one rollout program of :mod:`jaxsim.rollout` over :class:`jaxsim.shield.SupervisorWrapper`
(the shielded flag is a leaf of the wrapper; XLA's persistent compilation cache and the guides kept in
:func:`jaxsim.cache.cache_dir` make later starts fast), then the rollouts of ``n_envs`` environments with the same
seeds, unsupervised and supervised, in segments behind a progress bar. Returns a summary (also written to
``json_path``, atomically); plots go to ``plot_dir``.

Streams: the results table and the throughput line go to stdout; the progress bar, notes (a padded batch) and the
paths of the files written go to stderr (``quiet``: neither). ``mujoco.mjx``'s "Failed to import warp" lines,
printed to stdout when it is imported without the optional ``warp`` package, are dropped (:mod:`jaxsim._quiet`).
"""
from __future__ import annotations

import json
import os
import platform
import subprocess
import time
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim.cache import cache_dir, enable_compilation_cache
from symsup.io.atomic import write_text_atomic
from symsup.supervisor import Supervisor


def per_spec(supervised, unsupervised, order: tuple[str, ...]) -> dict[str, dict[str, int]]:
    """Per specification (in the model's ``order``): its violations and the environments violating it, in both
    runs."""
    out = {}
    for name in (n for n in order if n in supervised.spec_violations):
        su, un = supervised.spec_violations[name], unsupervised.spec_violations[name]
        out[name] = {"supervised_violations": int(su.sum()), "supervised_envs_violating": int((su > 0).sum()),
                     "unsupervised_violations": int(un.sum()), "unsupervised_envs_violating": int((un > 0).sum())}
    return out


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


def run_demo(n_envs: int = 1024, steps: int = 400, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None, segments: int = 8, gif: bool = True,
             cache: str | None = None) -> dict[str, Any]:
    """Synthesize (unless ``supervisor`` is given: one for the four-agent model, any engine and input form),
    compile, roll out unsupervised and supervised; returns the summary dict.

    ``epsilon``: probability per step that the policy acts at random (among the commands it may issue) instead
    of following the task; the random part is what an unsupervised loop lets violate the specification.
    ``n_envs``: environments counted in the results; the simulated batch is padded up to what the devices can
    shard (:func:`jaxsim.rollout.padded_batch`, said on stderr, ``simulated_envs`` in the summary) and the padding is dropped
    before anything is counted or drawn. ``segments``: at most this many rollout pieces between progress updates
    (the largest divisor of ``steps`` not above it: :func:`segment_count`). ``cache``: the cache folder (None:
    :func:`jaxsim.cache.cache_dir`; "": no cache). Timings: ``synthesis_seconds`` only when it synthesized (no
    ``supervisor``), ``tables_seconds`` for the lookup tables and the policy's guide.
    """
    if n_envs < 1 or steps < 1 or segments < 1:
        raise ValueError(f"n_envs ({n_envs}), steps ({steps}) and segments ({segments}) must be positive")
    if json_path:
        from symsup.io.atomic import check_writable
        check_writable(json_path)
    if plot_dir:
        from symsup.io.atomic import check_directory
        check_directory(plot_dir, "plot_dir")
    from jaxsim._quiet import import_mujoco_mjx
    import_mujoco_mjx()
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
    from rich.table import Table

    from jaxsim import rollout
    from jaxsim.des import table_bytes
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.manipulation.scenario import Fingers, compile_tables
    from jaxsim.shield import SupervisorWrapper
    from symsup import synthesize
    from symsup.examples.bundled import load_manipulation4

    wall = time.perf_counter()
    segments = segment_count(steps, segments)
    cache = cache_dir() if cache is None else cache or None
    enable_compilation_cache(cache and os.path.join(cache, "jax"))
    console = Console(quiet=quiet, stderr=True)               # progress and notes
    out = Console(quiet=quiet)                                # results
    n_devices = len(jax.devices())
    n_sim = rollout.padded_batch(n_envs, n_devices)
    if n_sim != n_envs:
        console.print(f"note: simulating {n_sim} environments for the {n_envs} requested (the batch is sharded "
                      f"over {n_devices} XLA devices); only the first {n_envs} count in the results")
    summary: dict[str, Any] = {"n_envs": n_envs, "simulated_envs": n_sim, "steps": steps, "segments": segments,
                               "seed": seed, "epsilon": epsilon, "machine": machine()}
    results = {}
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as prog:
        stage = prog.add_task("1/4 synthesizing supC (symbolic)" if supervisor is None else
                              "1/4 compiling the supervisor to tables", total=None)
        t0 = time.perf_counter()
        problem = load_manipulation4()
        if supervisor is None:
            sup = synthesize(problem)
            summary["synthesis_seconds"] = time.perf_counter() - t0
            prog.update(stage, description="1/4 compiling the supervisor to tables")
        else:
            sup = supervisor
        t0 = time.perf_counter()
        env = Fingers(problem, *compile_tables(sup))
        prog.update(stage, description="2/4 closed-loop paths of the supervisor (the policy's guide)")
        policy = env.policy(epsilon=epsilon, cache_dir=cache and os.path.join(cache, "guides"))
        comps, tables = env.components, env.tables
        summary.update(controlled_states=int(sup.controlled_states), tables_seconds=time.perf_counter() - t0,
                       table_bytes=table_bytes(tables), guide_bytes=table_bytes(policy.guide),
                       table_form=type(tables.psi).__name__)
        keys = jax.random.split(jax.random.PRNGKey(seed), n_sim)
        prog.update(stage, description=f"3/4 compiling the rollout ({n_sim} envs, both runs)")
        t0 = time.perf_counter()
        seg = steps // segments
        arms = {label: SupervisorWrapper(env, tables, shielded=label == "supervised")
                for label in ("unsupervised", "supervised")}
        f = rollout.compiled(n_sim, seg, trace_fn=env.trace)
        carry = rollout.start(arms["supervised"], policy, keys)
        exe = f.lower(arms["supervised"], policy, carry, jnp.int32(0)).compile()
        summary["compile_seconds"] = time.perf_counter() - t0
        prog.remove_task(stage)
        for label, wrapped in arms.items():
            bar = prog.add_task(f"4/4 rolling out, {label}", total=segments)
            t0 = time.perf_counter()
            carry = rollout.start(wrapped, policy, keys)
            traces = []
            for k in range(segments):
                carry, tr = exe(wrapped, policy, carry, jnp.int32(k * seg))
                traces.append(tr)
                jax.block_until_ready(carry)
                prog.advance(bar)
            seconds = time.perf_counter() - t0
            m = Outcome.of(carry.totals, n_envs)                                         # the padding dropped
            tr = jax.tree_util.tree_map(lambda *x: np.concatenate([np.asarray(a)[:n_envs] for a in x], axis=1),
                                        *traces)
            results[label] = (m, tr, seconds)
            prog.remove_task(bar)
    summary["env_steps_per_second"] = n_envs * steps / results["supervised"][2]
    summary["unsupervised_env_steps_per_second"] = n_envs * steps / results["unsupervised"][2]
    ms, mu = results["supervised"][0], results["unsupervised"][0]
    rate = lambda m: float(m.mismatches.sum() / max(int(m.detections.sum()), 1))  # noqa: E731
    summary.update(
        supervised_violations=int(ms.violations.sum()), unsupervised_violations=int(mu.violations.sum()),
        supervised_envs_violating=int((ms.violations > 0).sum()),
        unsupervised_envs_violating=int((mu.violations > 0).sum()),
        success_rate=float(ms.reached.mean()), unsupervised_success_rate=float(mu.reached.mean()),
        model_mismatches=int(ms.mismatches.sum()), unsupervised_model_mismatches=int(mu.mismatches.sum()),
        detections=int(ms.detections.sum()), unsupervised_detections=int(mu.detections.sum()),
        mismatch_rate=rate(ms), unsupervised_mismatch_rate=rate(mu),
        resynchronised=int(ms.resynced.sum()), unsupervised_resynchronised=int(mu.resynced.sum()),
        guided_commands=int(ms.guided.sum()), supervised_env_steps=n_envs * steps,
        blocked=int(ms.blocked.sum()), unsupervised_blocked=int(mu.blocked.sum()),
        completed_rate=float((ms.steps > 0).mean()), unsupervised_completed_rate=float((mu.steps > 0).mean()),
        device=str(jax.devices()[0].platform), devices=len(jax.devices()),
        per_spec=per_spec(ms, mu, comps.names))
    table = Table(title="manipulation demo: supervised vs unsupervised (same seeds, same policy)")
    for col in ("", "supervised", "unsupervised"):
        table.add_column(col)
    for name, key in (("violations", "violations"), ("envs with a violation", "envs_violating"),
                      ("model mismatches", "model_mismatches"), ("resynchronised", "resynchronised"),
                      ("blocked envs", "blocked")):
        table.add_row(name, str(summary[f"supervised_{key}" if key in ("violations", "envs_violating") else key]),
                      str(summary[f"unsupervised_{key}"]))
    table.add_row("mismatch rate (of detections)", f"{summary['mismatch_rate']:.3%}",
                  f"{summary['unsupervised_mismatch_rate']:.3%}")
    table.add_row("orientation reached", f"{summary['success_rate']:.1%}",
                  f"{summary['unsupervised_success_rate']:.1%}")
    table.add_row("done (reached, released)", f"{summary['completed_rate']:.1%}",
                  f"{summary['unsupervised_completed_rate']:.1%}")
    out.print(table)
    spec_table = Table(title="violations per specification (unsupervised; supervised: always 0)")
    for col in ("specification", "violations", "envs", "supervised"):
        spec_table.add_column(col, justify="left" if col == "specification" else "right")
    for name, row in summary["per_spec"].items():
        spec_table.add_row(name, str(row["unsupervised_violations"]), str(row["unsupervised_envs_violating"]),
                           str(row["supervised_violations"]))
    out.print(spec_table)
    out.print(f"{summary['env_steps_per_second']:,.0f} supervised env-steps/s on {n_envs} envs; compile "
              f"{summary['compile_seconds']:.1f} s")
    if plot_dir:
        summary["plots"] = _plots(plot_dir, comps.events, results, env.params.goal_angle, env.dt)
        if gif:
            summary["plots"].append(_gif(plot_dir, comps.events, results, env.params))
        for path in summary["plots"]:
            console.print(f"wrote {path}", highlight=False, markup=False, soft_wrap=True)
    summary["wall_seconds"] = time.perf_counter() - wall
    if json_path:
        write_json(json_path, summary)
        console.print(f"summary written to {json_path}", highlight=False, markup=False, soft_wrap=True)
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
        _, tr, _ = results[label]
        theta, ev, det = tr.theta, tr.event, tr.detected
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


def _gif(plot_dir: str, names: tuple[str, ...], results, p, envs: int = 3, every: int = 8, px: int = 170) -> str:
    """An animated top view (GIF) of the first ``envs`` environments, supervised (top row) and unsupervised: box,
    fingers, their normal contact forces (lines towards the box, 1 cm per N) and the latest DES events. Drawn
    with Pillow directly (matplotlib's animation writer took ~20 s for the same frames)."""
    from PIL import Image, ImageDraw

    from jaxsim.manipulation.detect import CHANNELS

    labels = ("supervised", "unsupervised")
    envs = min(envs, results["supervised"][1].theta.shape[0])     # a batch smaller than the panels asked for
    scale = px / 0.56                                     # the panel shows ±0.28 m
    corners = p.half_size * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]
    steps = results["supervised"][1].theta.shape[1]
    frames = []
    for t in range(0, steps, every):
        img = Image.new("RGB", (envs * px, 2 * px), "white")
        draw = ImageDraw.Draw(img)
        for r, label in enumerate(labels):
            tr = results[label][1]
            for k in range(envs):
                ox, oy = k * px + px / 2, r * px + px / 2
                pt = lambda xy: (ox + xy[0] * scale, oy - xy[1] * scale)  # noqa: E731
                x, y, th = (float(v) for v in tr.q[k, t, :3])
                rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
                draw.polygon([pt(c) for c in corners @ rot.T + [x, y]], fill="#b0b0b0")
                for i in range(4):
                    f = tr.q[k, t, 3 + 2 * i: 5 + 2 * i].astype(float)
                    d = np.array([x, y]) - f
                    d = d / max(np.linalg.norm(d), 1e-9) * 0.01 * float(tr.f_n[k, t, i])
                    (cx, cy), rad = pt(f), p.finger_radius * scale
                    draw.ellipse([cx - rad, cy - rad, cx + rad, cy + rad], fill=colours[i])
                    draw.line([pt(f), pt(f + d)], fill="black", width=2)
                lo = max(0, t - every + 1)
                bits = np.unpackbits(tr.detected[k, lo:t + 1], axis=-1, bitorder="little")[:, :len(CHANNELS)]
                evs = [names[e] for e in tr.event[k, lo:t + 1] if e >= 0]
                evs = list(dict.fromkeys(evs + [CHANNELS[c] for c in np.flatnonzero(bits.any(axis=0))]))[:4]
                head = f"{label} #{k}  t={t * p.timestep:.2f}s  theta={th:.2f}"
                draw.text((k * px + 4, r * px + 2), head, fill="black")
                draw.text((k * px + 4, r * px + px - 24), " ".join(evs[:2]) + "\n" + " ".join(evs[2:]),
                          fill="black")
        frames.append(img)
    os.makedirs(plot_dir, exist_ok=True)
    path = os.path.join(plot_dir, "manipulation.gif")
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=80, loop=0)
    return path
