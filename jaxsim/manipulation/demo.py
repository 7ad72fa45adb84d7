"""The demo behind ``symsup demo``: the fingers scenario rolled out unsupervised and supervised, its physical
failures counted and attributed to the specifications, plotted.

:func:`run_demo` builds the environment through the scenario, :func:`jaxsim.manipulation.scenario.fingers` for
``agents`` (3 … 8) fingers: with a ``supervisor`` of the scenario's model
(:func:`jaxsim.manipulation.scenario.fingers_problem`, also :func:`symsup.examples.bundled.load_manipulation`
with ``lift_hold=True``; any :class:`~symsup.supervisor.Supervisor`: either engine, from the ``.gen`` problem or
the CIF model), or without one, when the scenario synthesizes it with the symbolic engine and keeps it in the
cache. Stages: the supervisor (synthesized, read from the cache or given) and its lookup tables, the
policy's closed-loop guide (none where the closed loop is too large to list), compilation of one rollout program
of :mod:`jaxsim.rollout` over :class:`jaxsim.shield.SupervisorWrapper` (the shielded flag is a leaf of the wrapper;
its two compiled programs (:func:`jaxsim.rollout.programs`) and the guides kept in :func:`jaxsim.cache.cache_dir`
make later starts fast: ``programs_loaded`` in the summary names the programs read back instead of compiled),
then the rollouts of ``n_envs`` environments with the same seeds, unsupervised and supervised, in segments behind a
progress bar. Returns a summary (also written to ``json_path``, atomically); plots go to ``plot_dir``.

Physical failures (:mod:`jaxsim.manipulation.failures`: dropped, force over the fingertip's limit, collision) are
judged from the physics alone; a failure that follows a violation of specification NAME within the environment's
``failure_window`` K steps is attributed to NAME (:class:`jaxsim.manipulation.brax_env.Outcome`'s
``failed_after``). :func:`per_spec` summarises both per specification; a specification the unsupervised run
violated with no failure within K has no measured physical consequence (``physical_consequence`` false, "none
measured" in the table).

Streams: the results tables and the throughput line go to stdout; the progress bar, notes (a padded batch) and the
paths of the files written go to stderr (``quiet``: neither). ``mujoco.mjx``'s "Failed to import warp" lines,
printed to stdout when it is imported without the optional ``warp`` package, are dropped (:mod:`jaxsim._quiet`).
"""
from __future__ import annotations

import dataclasses
import os
import time
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim.cache import cache_dir
from jaxsim.manipulation.failures import KINDS as FAILURE_KINDS
from jaxsim.scenarios.demo import (Run, compare, consequence_cell, failure_summary, guide_bytes, machine,  # noqa: F401
                                   per_spec, roll_arms, segment_count, write_json)
from symsup.supervisor import Supervisor


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Frame:
    """What the demo records of every step: the scenario's :class:`jaxsim.manipulation.brax_env.Trace` and
    which physical failures began in it (bool[len(FAILURE_KINDS)])."""

    trace: Any
    failed: jax.Array


def frame(state) -> Frame:
    """The :class:`Frame` of a wrapped fingers state (the rollout's ``trace_fn``)."""
    from jaxsim.manipulation import brax_env

    return Frame(trace=brax_env.trace(state),
                 failed=jnp.stack([state.metrics[k] > 0 for k in FAILURE_KINDS]))


def run_demo(n_envs: int = 1024, steps: int = 400, seed: int = 0, json_path: str | None = None,
             plot_dir: str | None = "docs/figures", epsilon: float = 0.3, quiet: bool = False,
             supervisor: Supervisor | None = None, segments: int = 8, gif: bool = True,
             cache: str | None = None, agents: int = 4) -> dict[str, Any]:
    """Build the fingers scenario for ``agents`` fingers (under ``supervisor``, one of its model: any engine and
    input form; None: the scenario's, synthesized or cached), compile, roll out unsupervised and supervised;
    returns the summary dict.

    ``epsilon``: probability per step that the policy acts at random (among the commands it may issue) instead
    of following the task; the random part is what an unsupervised loop lets violate the specification.
    ``n_envs``: environments counted in the results; the simulated batch is padded up to what the devices can
    shard (:func:`jaxsim.rollout.padded_batch`, said on stderr, ``simulated_envs`` in the summary) and the padding
    is dropped before anything is counted or drawn. ``segments``: at most this many rollout pieces between progress
    updates (the largest divisor of ``steps`` not above it: :func:`segment_count`). ``cache``: the cache folder (None:
    :func:`jaxsim.cache.cache_dir`; "": no cache). Timings: ``synthesis_seconds`` only without ``supervisor``
    (the scenario's synthesis, or its cached result, and the tables), ``tables_seconds`` for the lookup tables
    of a given supervisor (0 otherwise) and the policy's guide.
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

    from jaxsim import rollout
    from jaxsim.des import table_bytes
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.manipulation.model import Params
    from jaxsim.manipulation.scenario import fingers

    Params(agents=agents)                                     # 3 … 8 fingers, else ValueError before any work
    wall = time.perf_counter()
    segments = segment_count(steps, segments)
    cache = cache_dir() if cache is None else cache or None
    console = Console(quiet=quiet, stderr=True)               # progress and notes
    out = Console(quiet=quiet)                                # results
    n_devices = len(jax.devices())
    n_sim = rollout.padded_batch(n_envs, n_devices)
    if n_sim != n_envs:
        console.print(f"note: simulating {n_sim} environments for the {n_envs} requested (the batch is sharded "
                      f"over {n_devices} XLA devices); only the first {n_envs} count in the results")
    summary: dict[str, Any] = {"scenario": "fingers", "agents": agents, "n_envs": n_envs, "simulated_envs": n_sim,
                               "steps": steps, "segments": segments, "seed": seed, "epsilon": epsilon,
                               "machine": machine()}
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as prog:
        stage = prog.add_task(f"1/4 synthesizing supC (symbolic, {agents} fingers; cached after the first run)"
                              if supervisor is None else "1/4 compiling the supervisor to tables", total=None)
        t0 = time.perf_counter()
        env = fingers(agents, supervisor=supervisor, cache=cache or "")
        if supervisor is None:
            summary["synthesis_seconds"] = time.perf_counter() - t0
            t0 = time.perf_counter()
        prog.update(stage, description="2/4 closed-loop paths of the supervisor (the policy's guide)")
        policy = env.policy(epsilon=epsilon, cache_dir=cache and os.path.join(cache, "guides"))
        comps, tables = env.components, env.tables
        summary.update(controlled_states=int(env.synthesis["controlled_states"]),
                       tables_seconds=time.perf_counter() - t0, table_bytes=table_bytes(tables),
                       guide_bytes=guide_bytes(policy),
                       table_form=type(tables.psi).__name__, failure_window=int(env.failure_window))
        keys = jax.random.split(jax.random.PRNGKey(seed), n_sim)
        prog.update(stage, description=f"3/4 compiling the rollout ({n_sim} envs, both runs)")
        results, info = roll_arms(env, tables, policy, keys, steps, segments, Outcome.of, n_envs, prog, stage,
                                  trace_fn=frame, cache=cache or "")
        summary.update(info)
    summary.update(compare(results, n_envs, steps, comps.names))
    for t in results_tables(summary):
        out.print(t)
    out.print(f"{summary['env_steps_per_second']:,.0f} supervised env-steps/s on {n_envs} envs; compile "
              f"{summary['compile_seconds']:.1f} s")
    if plot_dir:
        summary["plots"] = _plots(plot_dir, comps.events, env.channels, results, env.params.goal_angle, env.dt)
        if gif:
            summary["plots"].append(_gif(plot_dir, comps.events, env.channels, results, env.params,
                                          float(env.dt)))
        for path in summary["plots"]:
            console.print(f"wrote {path}", highlight=False, markup=False, soft_wrap=True)
    summary["wall_seconds"] = time.perf_counter() - wall
    if json_path:
        write_json(json_path, summary)
        console.print(f"summary written to {json_path}", highlight=False, markup=False, soft_wrap=True)
    return summary


def results_tables(summary: dict[str, Any]) -> list:
    """The two rich tables of a summary: supervised vs unsupervised, and per specification (unsupervised
    violations and the physical failures that followed them within K steps)."""
    from rich.table import Table

    n = summary["n_envs"]
    table = Table(title=f"{summary['agents']}-finger lift-and-turn: supervised vs unsupervised "
                        f"({n} envs, same seeds, same policy)")
    for col in ("", "supervised", "unsupervised"):
        table.add_column(col, justify="left" if not col else "right")
    for name, key in (("violations", "violations"), ("envs with a violation", "envs_violating"),
                      ("model mismatches", "model_mismatches"), ("resynchronised", "resynchronised"),
                      ("blocked envs", "blocked")):
        table.add_row(name, str(summary[f"supervised_{key}" if key in ("violations", "envs_violating") else key]),
                      str(summary[f"unsupervised_{key}"]))
    table.add_row("mismatch rate (of detections)", f"{summary['mismatch_rate']:.3%}",
                  f"{summary['unsupervised_mismatch_rate']:.3%}")
    table.add_row("envs with a physical failure", f"{summary['envs_failed']} ({summary['envs_failed'] / n:.1%})",
                  f"{summary['unsupervised_envs_failed']} ({summary['unsupervised_envs_failed'] / n:.1%})")
    for kind in FAILURE_KINDS:
        table.add_row(f"  failures: {kind.replace('_', ' ')}", str(summary["physical_failures"][kind]),
                      str(summary["unsupervised_physical_failures"][kind]))
    table.add_row("orientation reached", f"{summary['success_rate']:.1%}",
                  f"{summary['unsupervised_success_rate']:.1%}")
    table.add_row("done (reached, released)", f"{summary['completed_rate']:.1%}",
                  f"{summary['unsupervised_completed_rate']:.1%}")
    k = summary["failure_window"]
    specs = Table(title=f"per specification: violations (unsupervised) and the physical failures that followed "
                        f"one within K = {k} steps")
    for col in ("specification", "violations", "envs", f"failures within {k} steps (envs)", "supervised"):
        specs.add_column(col, justify="left" if col == "specification" else "right")
    for name, row in summary["per_spec"].items():
        specs.add_row(name, str(row["unsupervised_violations"]), str(row["unsupervised_envs_violating"]),
                      consequence_cell(row),
                      f"{row['supervised_violations']} viol., {row['supervised_failures_within_k']} fail.")
    return [table, specs]


def _plots(plot_dir: str, names: tuple[str, ...], channels: tuple[str, ...], results: dict[str, Run],
           goal: float, dt: float) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(plot_dir, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    marks = {"rotate": ("^", "tab:green"), "relocate_": ("s", "tab:blue"), "adjust_grasp": ("D", "tab:orange"),
             "unstable_contact": ("x", "tab:red"), "no_force_closure": ("v", "tab:purple"),
             "reoriented": ("*", "gold")}
    for ax, label in zip(axes, ("supervised", "unsupervised")):
        fr = results[label].frames
        theta, ev, det = fr.trace.theta, fr.trace.event, fr.trace.detected
        t = np.arange(theta.shape[1]) * float(dt)
        for k in range(min(6, theta.shape[0])):
            ax.plot(t, theta[k], lw=1)
            bits = np.unpackbits(det[k], axis=-1, bitorder="little")[:, :len(channels)]
            for key, (mk, col) in marks.items():
                hit = np.array([(ev[k, s] >= 0 and names[ev[k, s]].startswith(key)) or
                                any(bits[s, c] and channels[c].startswith(key) for c in range(len(channels)))
                                for s in range(theta.shape[1])])
                ax.scatter(t[hit], theta[k][hit], marker=mk, color=col, s=18, zorder=3,
                           label=key if k == 0 else None)
            hit = fr.failed[k].any(axis=-1)
            ax.scatter(t[hit], theta[k][hit], marker="X", color="black", s=40, zorder=4,
                       label="physical failure" if k == 0 else None)
        ax.axhline(goal, ls="--", color="k", lw=0.8)
        ax.set_title(f"object orientation, {label} ({min(6, theta.shape[0])} envs)")
        ax.set_xlabel("time [s]")
    axes[0].set_ylabel("θ [rad]")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    p1 = os.path.join(plot_dir, "manipulation_orientation.png")
    fig.savefig(p1, dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    labels = ("supervised", "unsupervised")
    out = [r.outcome for r in (results[x] for x in labels)]
    bars = (("envs violating a spec", [float((m.violations > 0).mean()) for m in out]),
            ("envs with a physical failure", [float(np.mean(m.failed)) for m in out]),
            ("orientation reached", [float(m.reached.mean()) for m in out]),
            ("envs with a model mismatch", [float((m.mismatches > 0).mean()) for m in out]))
    xs, w = np.arange(2), 0.2
    for j, (name, vals) in enumerate(bars):
        ax.bar(xs + (j - 1.5) * w, vals, width=w, label=name)
    ax.set_xticks(xs, labels)
    ax.set_ylim(0, 1)
    ax.set_ylabel("fraction of environments")
    ax.legend(fontsize=8)
    fig.tight_layout()
    p2 = os.path.join(plot_dir, "manipulation_rates.png")
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return [p1, p2]


# --- the animated side view ----------------------------------------------------------------------------------------

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf")
"""Finger colours, cycling (matplotlib's tab10 without its grey and olive)."""
INKS = ("#ffffff", "#f4f4f4", "#c0c0c0", "#b0b0b0", "#808080", "#606060", "#505050", "#404040", "#303030",
        "#000000", "#c00000")
"""The other colours the GIF draws with: backgrounds, object, pegs, text, frames."""
VIEW = (-0.32, 0.32, -0.30, 0.34)
"""The scene's window in the world, metres: x from, x to, y from, y to (y up)."""


@dataclasses.dataclass(frozen=True)
class PanelLayout:
    """One GIF panel, pixels: ``width`` × ``height``; the header band (``head_lines`` lines of ``line`` px) on
    top, the scene (``scene`` = x0, y0, x1, y1), then the events band (``event_lines``) and the failures band
    (``fail_lines``); ``margin`` around the text."""

    width: int
    height: int
    scene: tuple[int, int, int, int]
    line: int
    margin: int
    head_lines: int
    event_lines: int
    fail_lines: int

    def text_rows(self) -> dict[str, list[int]]:
        """The top y of every text line, per band ("head", "events", "failures")."""
        m, y1 = self.margin, self.scene[3]
        return {"head": [m + i * self.line for i in range(self.head_lines)],
                "events": [y1 + m + i * self.line for i in range(self.event_lines)],
                "failures": [y1 + m + (self.event_lines + i) * self.line for i in range(self.fail_lines)]}


def palette():
    """The GIF's fixed palette (a Pillow "P" image): :data:`COLOURS` and :data:`INKS`, each also blended 1/4, 1/2
    and 3/4 into white and into the scene's background (the anti-aliased edges), and a grey ramp (text). Frames
    are mapped onto it without dithering: a fixed palette is ~50× faster than choosing one per frame, and every
    flat colour drawn is exact."""
    from PIL import Image

    rgb = lambda c: np.array([int(c[i:i + 2], 16) for i in (1, 3, 5)], float)  # noqa: E731
    base = [rgb(c) for c in COLOURS + INKS]
    grounds = (rgb("#ffffff"), rgb("#f4f4f4"))
    blends = [a * (1 - w) + g * w for a in base for g in grounds for w in (0.25, 0.5, 0.75)]
    ramp = [np.full(3, v, float) for v in range(0, 256, 8)]
    colours = list(base)
    for c in blends + ramp:                      # Pillow's palette lookup is coarse: no two entries close
        if min(np.abs(c - k).max() for k in colours) > 8:
            colours.append(c)
    colours = np.rint(np.array(colours[:256])).astype(np.uint8)
    img = Image.new("P", (1, 1))
    img.putpalette(list(colours.ravel()) + [0] * (768 - colours.size))
    return img


def label_font(size: int = 13):
    """DejaVu Sans (matplotlib's, which has θ) at ``size`` px, else Pillow's default font."""
    from PIL import ImageFont

    try:
        from matplotlib import font_manager

        path = font_manager.findfont(font_manager.FontProperties(family="DejaVu Sans"), fallback_to_default=True)
        return ImageFont.truetype(path, size)
    except (ImportError, OSError, ValueError):
        try:
            return ImageFont.load_default(size=size)
        except TypeError:                                 # Pillow without FreeType sizes
            return ImageFont.load_default()


def _text_width(draw, text: str, font) -> int:
    box = draw.textbbox((0, 0), text, font=font)
    return int(np.ceil(box[2] - min(box[0], 0)))


def wrap(draw, tokens: list[str], font, width: int, max_lines: int | None = None) -> list[str]:
    """``tokens`` joined by two spaces into lines at most ``width`` px wide (a token wider than that alone on its
    line, cut with "…"); at most ``max_lines`` lines (the tokens that do not fit dropped, the last line ending
    with "…")."""
    def fit(text: str) -> str:
        while text and _text_width(draw, text, font) > width:
            text = text[:-2] + "…" if len(text) > 1 else ""
        return text

    lines: list[str] = []
    for tok in tokens:
        if lines and _text_width(draw, f"{lines[-1]}  {tok}", font) <= width:
            lines[-1] = f"{lines[-1]}  {tok}"
        else:
            lines.append(fit(tok))
    if max_lines is not None and len(lines) > max_lines:
        lines = lines[:max_lines]
        lines[-1] = fit(lines[-1] + " …") if max_lines else ""
    return lines


def failure_label(kind: str, seconds: float) -> str:
    """The panel's mark of a physical failure of ``kind`` that began at ``seconds``."""
    return f"{kind.upper()} at {seconds:.2f} s"


def panel_layout(draw, font, names: tuple[str, ...], scene_px: int = 300, event_lines: int = 2) -> PanelLayout:
    """A panel that holds the scene (``scene_px`` wide) and the widest labels of a model with event and
    channel ``names``: the header, ``event_lines`` lines of the recent events, and all three failure kinds
    (wrapped to the panel's width)."""
    margin = 6
    asc, desc = font.getmetrics() if hasattr(font, "getmetrics") else (11, 3)
    line = asc + desc + 3
    longest = max((_text_width(draw, n, font) for n in names), default=0)
    head = max(_text_width(draw, h, font) for h in ("unsupervised · env 00000 · FAILED · DONE",
                                                     "t = 00.00 s   θ = -0.00 rad"))
    fail = max(_text_width(draw, failure_label(k, 10.0), font) for k in FAILURE_KINDS)
    width = max(scene_px, longest, head, fail) + 2 * margin
    fail_lines = len(wrap(draw, [failure_label(k, 10.0) for k in FAILURE_KINDS], font, width - 2 * margin))
    view_w, view_h = VIEW[1] - VIEW[0], VIEW[3] - VIEW[2]
    scene_h = int(round(width * view_h / view_w))
    top = 2 * margin + 2 * line
    height = top + scene_h + 2 * margin + (event_lines + fail_lines) * line
    return PanelLayout(width=width, height=height, scene=(0, top, width, top + scene_h), line=line, margin=margin,
                       head_lines=2, event_lines=event_lines, fail_lines=fail_lines)


def panel_labels(draw, font, layout: PanelLayout, head: list[str], events: list[str],
                 fails: list[str]) -> list[tuple[tuple[int, int], str, str]]:
    """The texts of one panel: (top-left, text, colour) for the header lines, the recent events (wrapped, at
    most ``event_lines`` lines) and the failures so far (red, wrapped)."""
    rows = layout.text_rows()
    inner = layout.width - 2 * layout.margin
    out = []
    for y, text in zip(rows["head"], (wrap(draw, [h], font, inner)[0] for h in head)):
        out.append(((layout.margin, y), text, "black"))
    for y, text in zip(rows["events"], wrap(draw, events, font, inner, layout.event_lines)):
        out.append(((layout.margin, y), text, "#404040"))
    for y, text in zip(rows["failures"], wrap(draw, fails, font, inner, layout.fail_lines)):
        out.append(((layout.margin, y), text, "#c00000"))
    return out


TITLE = ("Same seed, same policy:", "left without the supervisor,", "right supervised.", "Gravity ↓;",
         "fingers (colours) on arms from their bases;", "black: contact forces, 1 cm per N.")
"""The GIF's caption, in pieces that :func:`wrap` keeps whole."""


def title_lines(draw, font, width: int, margin: int = 6) -> list[str]:
    """The caption (:data:`TITLE`) wrapped to an image ``width`` px wide."""
    return wrap(draw, list(TITLE), font, width - 2 * margin)


def gif_envs(unsupervised_failed: np.ndarray, pairs: int = 2) -> list[int]:
    """The environments the GIF shows (each unsupervised beside its supervised twin): the first ``pairs`` whose
    unsupervised run had a physical failure, filled up with the first others (env 0 when none failed)."""
    failed = np.flatnonzero(unsupervised_failed)
    rest = np.flatnonzero(~np.asarray(unsupervised_failed, bool))
    return [int(k) for k in np.concatenate([failed, rest])[:pairs]]


def _scene(img, fr: Frame, k: int, t: int, p) -> None:
    """Draw env ``k`` at step ``t`` (side view, y up) onto ``img`` (the scene only: what leaves it is cut)."""
    from PIL import ImageDraw

    from jaxsim.manipulation import model

    draw = ImageDraw.Draw(img)
    w, h = img.size
    scale = w / (VIEW[1] - VIEW[0])
    pt = lambda xy: ((xy[0] - VIEW[0]) * scale, (VIEW[3] - xy[1]) * scale)  # noqa: E731
    disc = lambda c, r, **kw: draw.ellipse([c[0] - r, c[1] - r, c[0] + r, c[1] + r], **kw)  # noqa: E731
    # gravity: an arrow in the top-left corner
    gx, gy = 14, 10
    draw.line([(gx, gy), (gx, gy + 26)], fill="#808080", width=2)
    draw.polygon([(gx - 5, gy + 20), (gx + 5, gy + 20), (gx, gy + 30)], fill="#808080")
    # the support: posts under the two pegs
    for c in model.pegs(p):
        top, foot = pt(c), pt((c[0], VIEW[2]))
        draw.line([top, foot], fill="#606060", width=3)
        disc(top, p.peg_radius * scale + 1, fill="#303030")
    x, y, th = (float(v) for v in fr.trace.q[k, t, :3])
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    corners = p.half_size * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])
    draw.polygon([pt(c) for c in corners @ rot.T + [x, y]], fill="#b0b0b0", outline="#505050")
    draw.line([pt((x, y)), pt(np.array([x, y]) + rot @ [p.half_size, 0])], fill="#505050", width=1)
    bases = model.bases(p)
    for i in range(p.agents):
        colour = COLOURS[i % len(COLOURS)]
        f = fr.trace.q[k, t, 3 + 2 * i: 5 + 2 * i].astype(float)
        b = bases[i]
        draw.line([pt(b), pt(f)], fill=colour, width=1)
        draw.rectangle([pt(b)[0] - 4, pt(b)[1] - 4, pt(b)[0] + 4, pt(b)[1] + 4], outline=colour, width=2)
        d = np.array([x, y]) - f
        d = d / max(np.linalg.norm(d), 1e-9) * 0.01 * float(fr.trace.f_n[k, t, i])
        disc(pt(f), p.finger_radius * scale, fill=colour)
        draw.line([pt(f), pt(f + d)], fill="black", width=2)


def _gif(plot_dir: str, names: tuple[str, ...], channels: tuple[str, ...], results: dict[str, Run], p,
         dt: float, pairs: int = 2, every: int = 8, scene_px: int = 300) -> str:
    """An animated side view (GIF; y up, gravity down): per row, an environment whose unsupervised run has a
    physical failure (:func:`gif_envs`) beside its supervised twin (the same seed): pegs, object, the N fingers
    (colours cycling) with their bases and normal contact forces (lines towards the object, 1 cm per N), the
    latest DES events and, from the step it begins, each physical failure ("DROPPED at 1.20 s"; the panel framed
    in red, FAILED in its header; DONE from the step reoriented is detected, when the episode ends: the fingers
    let go, and what the object does next counts no failure); a caption (:func:`title_lines`) on top. Drawn with
    Pillow directly (matplotlib's animation writer took ~20 s for the same frames), on the fixed :func:`palette`."""
    from PIL import Image, ImageDraw

    columns = ("unsupervised", "supervised")
    envs = gif_envs(results["unsupervised"].outcome.failed, pairs)
    font = label_font()
    lay = panel_layout(ImageDraw.Draw(Image.new("RGB", (1, 1))), font, tuple(names) + tuple(channels), scene_px)
    x0, y0, x1, y1 = lay.scene
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    title = title_lines(probe, font, len(columns) * lay.width, lay.margin)
    top = 2 * lay.margin + len(title) * lay.line
    done = channels.index("reoriented") if "reoriented" in channels else None
    steps = results["supervised"].frames.trace.theta.shape[1]
    ticks = list(range(0, steps, every))
    if ticks[-1] != steps - 1:
        ticks.append(steps - 1)
    first = {label: [[int(np.argmax(results[label].frames.failed[k, :, j]))
                      if results[label].frames.failed[k, :, j].any() else None
                      for j in range(len(FAILURE_KINDS))] for k in envs] for label in columns}
    frames, pal = [], palette()
    for t in ticks:
        img = Image.new("RGB", (len(columns) * lay.width, top + len(envs) * lay.height), "white")
        draw = ImageDraw.Draw(img)
        for i, text in enumerate(title):
            draw.text((lay.margin, lay.margin + i * lay.line), text, fill="black", font=font)
        for r, k in enumerate(envs):
            for c, label in enumerate(columns):
                fr = results[label].frames
                ox, oy = c * lay.width, top + r * lay.height
                scene = Image.new("RGB", (x1 - x0, y1 - y0), "#f4f4f4")
                _scene(scene, fr, k, t, p)
                img.paste(scene, (ox + x0, oy + y0))
                lo = max(0, t - every + 1)
                bits = np.unpackbits(fr.trace.detected[k, lo:t + 1], axis=-1, bitorder="little")[:, :len(channels)]
                evs = [names[e] for e in fr.trace.event[k, lo:t + 1] if e >= 0]
                evs = list(dict.fromkeys(evs + [channels[j] for j in np.flatnonzero(bits.any(axis=0))]))
                hits = sorted((s, j) for j, s in enumerate(first[label][r]) if s is not None and s <= t)
                fails = [failure_label(FAILURE_KINDS[j], (s + 1) * dt) for s, j in hits]
                reoriented = done is not None and bool(
                    np.unpackbits(fr.trace.detected[k, :t + 1], axis=-1, bitorder="little")[:, done].any())
                head = [f"{label} · env {k}" + (" · FAILED" if fails else "") + (" · DONE" if reoriented else ""),
                        f"t = {(t + 1) * dt:.2f} s   θ = {float(fr.trace.theta[k, t]):.2f} rad"]
                for (tx, ty), text, fill in panel_labels(draw, font, lay, head, evs, fails):
                    draw.text((ox + tx, oy + ty), text, fill=fill, font=font)
                draw.rectangle([ox, oy, ox + lay.width - 1, oy + lay.height - 1],
                               outline="#c00000" if fails else "#c0c0c0", width=3 if fails else 1)
        frames.append(img.quantize(palette=pal, dither=Image.Dither.NONE))
    os.makedirs(plot_dir, exist_ok=True)
    path = os.path.join(plot_dir, "manipulation.gif")
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=80, loop=0)
    return path
