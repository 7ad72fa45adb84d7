"""The transport demo's animated top view (GIF): per row an environment whose unsupervised run failed, beside
its supervised twin (the same seed).

The object is drawn grey, the goal as a dashed outline of the object at its goal pose, each robot a disk in the
fingers' colours (hollow while idle); the panel's header names the latest events and, from the step it begins,
each physical failure (the panel framed in red).
"""
from __future__ import annotations

import os

import numpy as np

from jaxsim.manipulation.demo import COLOURS, gif_envs, label_font, palette
from jaxsim.transport.model import Params
from jaxsim.transport.sim import IDLE, KINDS

SCENE = (340, 300)
"""Pixels of a panel's scene: x from −0.8 m to 0.65 m, y over ±0.64 m (scaled to fit)."""
VIEW = (-0.8, 0.65, -0.64, 0.64)


def _to_px(xy: np.ndarray) -> np.ndarray:
    x0, x1, y0, y1 = VIEW
    s = min(SCENE[0] / (x1 - x0), SCENE[1] / (y1 - y0))
    return np.stack([(xy[..., 0] - x0) * s, (y1 - xy[..., 1]) * s], axis=-1)


def _box(pose: np.ndarray, p: Params) -> np.ndarray:
    a, b = p.half_depth, p.half_width
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return np.array([[-a, -b], [a, -b], [a, b], [-a, b]]) @ np.array([[c, s], [-s, c]]) + pose[:2]


def _scene(draw, ox: int, oy: int, q: np.ndarray, mode: np.ndarray, p: Params) -> None:
    goal = [tuple(v + (ox, oy)) for v in _to_px(_box(np.array([p.goal_distance, 0.0, 0.0]), p))]
    for a, b in zip(goal, goal[1:] + goal[:1]):
        draw.line([a, b], fill="#808080", width=1)
    draw.polygon([tuple(v + (ox, oy)) for v in _to_px(_box(q[:3], p))], fill="#b0b0b0", outline="#404040")
    x0, x1, y0, y1 = VIEW
    r = p.radius * min(SCENE[0] / (x1 - x0), SCENE[1] / (y1 - y0))
    for j, (x, y) in enumerate(_to_px(q[3:].reshape(-1, 2))):
        colour = COLOURS[j % len(COLOURS)]
        box = [ox + x - r, oy + y - r, ox + x + r, oy + y + r]
        if mode[j] == IDLE:
            draw.ellipse(box, outline=colour, width=2)
        else:
            draw.ellipse(box, fill=colour)


def gif(plot_dir: str, runs, names: tuple[str, ...], channels: tuple[str, ...], p: Params, dt: float,
        pairs: int = 2, every: int = 3) -> str:
    """Write ``transport.gif`` under ``plot_dir`` from the demo's arms (frames:
    :class:`jaxsim.transport.env.Frame`); returns its path."""
    from PIL import Image, ImageDraw

    columns = ("unsupervised", "supervised")
    envs = gif_envs(runs["unsupervised"].outcome.failed, pairs)
    font = label_font()
    line, head = 16, 4
    width, height = SCENE[0] + 12, SCENE[1] + head * line + 12
    steps = runs["supervised"].frames.q.shape[1]
    frames, pal = [], palette()
    for t in list(range(0, steps, every)) + ([steps - 1] if (steps - 1) % every else []):
        img = Image.new("RGB", (len(columns) * width, 2 * line + len(envs) * height), "white")
        draw = ImageDraw.Draw(img)
        draw.text((6, 4), "Same seed, same policy: left without the supervisor, right supervised.", fill="black",
                  font=font)
        for r, k in enumerate(envs):
            for c, label in enumerate(columns):
                fr = runs[label].frames
                ox, oy = c * width, 2 * line + r * height
                bits = np.unpackbits(fr.detected[k, :t + 1], axis=-1, bitorder="little")[:, :len(channels)]
                fails = [(int(np.argmax(fr.failed[k, :t + 1, j])), KINDS[j]) for j in range(len(KINDS))
                         if fr.failed[k, :t + 1, j].any()]
                lo = max(0, t - 8 * every)
                recent = [names[e] for e in fr.event[k, lo:t + 1] if e >= 0]
                recent += [channels[j] for j in np.flatnonzero(bits[lo:].any(axis=0))]
                recent = list(dict.fromkeys(recent))[-5:]
                q = np.asarray(fr.q[k, t])
                text = [f"{label} · env {k}", f"t = {(t + 1) * dt:.2f} s · heading error {abs(q[2]):.2f} rad",
                        " ".join(recent),
                        " ".join(f"{kind.upper()} at {(s + 1) * dt:.2f} s" for s, kind in fails)]
                for i, row in enumerate(text):
                    draw.text((ox + 6, oy + 4 + i * line), row, fill="#c00000" if i == 3 else "black", font=font)
                _scene(draw, ox + 6, oy + head * line + 6, q, np.asarray(fr.mode[k, t]), p)
                draw.rectangle([ox, oy, ox + width - 1, oy + height - 1], outline="#c00000" if fails else "#c0c0c0",
                               width=3 if fails else 1)
        frames.append(img.quantize(palette=pal, dither=Image.Dither.NONE))
    os.makedirs(plot_dir, exist_ok=True)
    path = os.path.join(plot_dir, "transport.gif")
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=60, loop=0)
    return path
