"""The part-feeder demo's animated top view (GIF): per row an environment whose unsupervised run failed, beside
its supervised twin (the same seed).

The belt is drawn grey between its edges (the entry and exit lines across it), the fences as paddles in the
fingers' colours from their hinges, the part as a rectangle with a mark on its long axis (green while within
``exit_tol`` of the target orientation θ ≡ 0 mod π, orange otherwise); the panel's header names the latest
events and, from the step it begins, each physical failure (the panel framed in red).
"""
from __future__ import annotations

import os

import numpy as np

from jaxsim.manipulation.demo import COLOURS, label_font, gif_envs, palette
from jaxsim.part_feeder.model import Params
from jaxsim.part_feeder.sim import KINDS

WIDTH = 420
"""Pixels of a panel's scene, along the belt."""


def _view(p: Params) -> tuple[float, float, float, float]:
    """The scene's window in the world, metres: x from, x to, y from, y to."""
    return -0.05, p.exit_x + 0.03, p.hinge_y - 0.02, p.belt_width / 2 + 0.03


def _scene(q: np.ndarray, p: Params, size: tuple[int, int]):
    """Belt, fences and part at joint positions ``q``, as an image of ``size`` (what leaves the window is cut)."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", size, "white")
    draw = ImageDraw.Draw(img)
    x0, x1, y0, y1 = _view(p)
    s = WIDTH / (x1 - x0)
    px = lambda x, y: ((x - x0) * s, (y1 - y) * s)  # noqa: E731
    draw.rectangle([px(x0, p.belt_width / 2), px(x1, -p.belt_width / 2)], fill="#c0c0c0")
    draw.line([px(0.0, p.belt_width / 2), px(0.0, -p.belt_width / 2)], fill="#808080", width=1)
    draw.line([px(p.exit_x, p.belt_width / 2), px(p.exit_x, -p.belt_width / 2)], fill="#808080", width=1)
    for k, x in enumerate(p.fence_x):
        phi = q[3 + k]
        tip = (x + p.fence_length * np.cos(phi), p.hinge_y + p.fence_length * np.sin(phi))
        draw.line([px(x, p.hinge_y), px(*tip)], fill=COLOURS[k % len(COLOURS)],
                  width=max(2, int(2 * p.fence_radius * s)))
        cx, cy = px(x, p.hinge_y)
        draw.ellipse([cx - 3, cy - 3, cx + 3, cy + 3], fill="#303030")
    c, sn = np.cos(q[2]), np.sin(q[2])
    rot = np.array([[c, -sn], [sn, c]])
    half = np.array([p.half_length, p.half_width])
    corners = (np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * half) @ rot.T + q[:2]
    draw.polygon([px(*v) for v in corners], fill="#606060", outline="#303030")
    err = abs((q[2] + np.pi / 2) % np.pi - np.pi / 2)
    axis = (q[:2] - rot[:, 0] * p.half_length * 0.8, q[:2] + rot[:, 0] * p.half_length * 0.8)
    draw.line([px(*axis[0]), px(*axis[1])], fill="#2ca02c" if err < p.exit_tol else "#ff7f0e", width=2)
    return img


def gif(plot_dir: str, runs, names: tuple[str, ...], channels: tuple[str, ...], p: Params, dt: float,
        pairs: int = 2, every: int = 4) -> str:
    """Write ``part_feeder.gif`` under ``plot_dir`` from the demo's arms (frames:
    :class:`jaxsim.part_feeder.env.Frame`); returns its path."""
    from PIL import Image, ImageDraw

    columns = ("unsupervised", "supervised")
    envs = gif_envs(runs["unsupervised"].outcome.failed, pairs)
    font = label_font()
    line, head = 16, 3
    x0, x1, y0, y1 = _view(p)
    scene_h = int(WIDTH * (y1 - y0) / (x1 - x0))
    width, height = WIDTH + 12, scene_h + head * line + 12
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
                recent = list(dict.fromkeys(recent))[-4:]
                text = [f"{label} · env {k} · t = {(t + 1) * dt:.2f} s", " ".join(recent),
                        " ".join(f"{kind.upper()} at {(s + 1) * dt:.2f} s" for s, kind in fails)]
                for i, row in enumerate(text):
                    draw.text((ox + 6, oy + 4 + i * line), row, fill="#c00000" if i == 2 else "black", font=font)
                img.paste(_scene(np.asarray(fr.q[k, t]), p, (WIDTH, scene_h)), (ox + 6, oy + head * line + 6))
                draw.rectangle([ox, oy, ox + width - 1, oy + height - 1], outline="#c00000" if fails else "#c0c0c0",
                               width=3 if fails else 1)
        frames.append(img.quantize(palette=pal, dither=Image.Dither.NONE))
    os.makedirs(plot_dir, exist_ok=True)
    path = os.path.join(plot_dir, "part_feeder.gif")
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=80, loop=0)
    return path
