"""Dynamic workspaces of a disk pushed by a point robot (seed §3.5, Figures 5–7).

The robot is a point free in the circle |p| ≤ R; the disk has radius r and its center at distance d from
the origin (WLOG c = (d, 0)).  Reachable contacts are the perimeter points p(β) = c + r(cos β, sin β) with
|p(β)| ≤ R; the force at p(β) lies in the friction cone of half-angle α about the inward normal −e(β).

* Small-time accessible (Prop. 1): some reachable contact force has a line of action missing the COM.
* Locally controllable (Prop. 3): some reachable contact forces have concurrent lines of action, meeting
  at a point C ≠ COM, whose linear parts positively span the plane.

Both are decided numerically: the reachable arc by root-finding on |p(β)| − R, concurrency points C by
enumerating intersections of friction-cone edge lines, positive spanning by the largest angular gap of
the realisable directions (< π).  The radii are found by scanning d and bisecting the predicate changes.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from scipy.optimize import brentq

from ._x64 import x64


class WorkspaceRadii(NamedTuple):
    """Outer radii of the small-time accessible and the locally controllable workspaces."""

    accessible: float
    controllable: float


def reachable_arc(d: float, R: float, r: float) -> tuple[float, float] | None:
    """Half-width ψ_max of the arc of contacts facing the origin (β = π + ψ, |ψ| ≤ ψ_max).

    Returns (π, ψ_max) as (center angle, half-width); ``None`` when no perimeter point is reachable.
    """
    g = lambda psi: (d - r * np.cos(psi)) ** 2 + (r * np.sin(psi)) ** 2 - R**2  # noqa: E731  |p|² − R²
    if g(0.0) > 0:  # nearest perimeter point outside the robot's circle
        return None
    if g(np.pi) <= 0:  # whole perimeter reachable (|p| is increasing in ψ on [0, π] for d > 0)
        return np.pi, np.pi
    return np.pi, float(brentq(g, 0.0, np.pi, xtol=1e-14))


def _contacts(d: float, r: float, half: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    psi = np.linspace(-half, half, n) if half < np.pi else np.linspace(-np.pi, np.pi, n, endpoint=False)
    beta = np.pi + psi
    e = np.stack([np.cos(beta), np.sin(beta)], 1)
    return np.array([d, 0.0]) + r * e, -e  # points, inward normals


def _rot(v: np.ndarray, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], -1)


@jax.jit
def _span_margin(C: jnp.ndarray, pts: jnp.ndarray, nrm: jnp.ndarray, cos_a: jnp.ndarray) -> jnp.ndarray:
    """π − (largest angular gap) of the directions realisable along lines through each C (M, 2)."""
    v = C[:, None, :] - pts[None]  # (M, m, 2)
    dist = jnp.linalg.norm(v, axis=-1)
    u = v / jnp.maximum(dist, 1e-300)[..., None]
    dot = jnp.sum(u * nrm[None], -1)
    eps = 1e-9
    fwd = (dot >= cos_a - eps) & (dist > 1e-12)  # push along +u (towards C)
    bwd = (-dot >= cos_a - eps) & (dist > 1e-12)  # push along −u
    ang = jnp.arctan2(u[..., 1], u[..., 0])
    back = jnp.where(ang > 0, ang - jnp.pi, ang + jnp.pi)
    angles = jnp.concatenate([jnp.where(fwd, ang, jnp.inf), jnp.where(bwd, back, jnp.inf)], 1)
    a = jnp.sort(angles, axis=1)
    k = jnp.sum(jnp.isfinite(a), axis=1)
    gaps = jnp.where(jnp.isfinite(a[:, 1:]), a[:, 1:] - a[:, :-1], 0.0)
    last = jnp.take_along_axis(a, jnp.maximum(k - 1, 0)[:, None], 1)[:, 0]
    wrap = a[:, 0] + 2 * jnp.pi - last
    max_gap = jnp.maximum(gaps.max(1), wrap)
    return jnp.where(k >= 3, jnp.pi - max_gap, -jnp.pi)


def _edge_line_intersections(pts: np.ndarray, nrm: np.ndarray, alpha: float) -> np.ndarray:
    """All pairwise intersections of the friction-cone edge lines (normals when α = 0)."""
    dirs = np.concatenate([_rot(nrm, alpha), _rot(nrm, -alpha)])
    P = np.concatenate([pts, pts])
    i, j = np.triu_indices(len(P), 1)
    d1, d2, dp = dirs[i], dirs[j], P[j] - P[i]
    den = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    ok = np.abs(den) > 1e-9
    t = (dp[:, 0] * d2[:, 1] - dp[:, 1] * d2[:, 0]) / np.where(ok, den, 1.0)
    C = P[i] + t[:, None] * d1
    return np.where(ok[:, None], C, np.nan)  # fixed shape (no recompiles); NaN = parallel pair


@x64
def controllability_margin(d: float, R: float, r: float, alpha: float, com: np.ndarray, n_contacts: int = 25) -> float:
    """Best positive-spanning margin over concurrency points C ≠ COM (> 0 ⇔ locally controllable)."""
    arc = reachable_arc(d, R, r)
    if arc is None:
        return -np.pi
    pts, nrm = _contacts(d, r, arc[1], n_contacts)
    C = _edge_line_intersections(pts, nrm, alpha)
    valid = np.isfinite(C).all(1) & (np.linalg.norm(np.nan_to_num(C) - com, axis=1) > 1e-6 * r)
    m = np.asarray(_span_margin(jnp.asarray(np.nan_to_num(C)), jnp.asarray(pts), jnp.asarray(nrm), jnp.cos(alpha)))
    return float(np.max(np.where(valid, m, -np.pi)))


def accessible(d: float, R: float, r: float, alpha: float, com: np.ndarray, n_contacts: int = 25) -> bool:
    """Some reachable contact force (cone edge or normal) has a line of action missing the COM."""
    arc = reachable_arc(d, R, r)
    if arc is None:
        return False
    pts, nrm = _contacts(d, r, arc[1], n_contacts)
    dirs = np.concatenate([_rot(nrm, a) for a in (alpha, -alpha)])
    arm = np.concatenate([pts, pts]) - com
    tau = arm[:, 0] * dirs[:, 1] - arm[:, 1] * dirs[:, 0]
    return bool(np.max(np.abs(tau)) > 1e-9 * r)


def _intervals(pred, hi: float, n_scan: int, xtol: float) -> list[tuple[float, float]]:
    """Sub-intervals of (0, hi] where ``pred`` holds: scan, then bisect every change of value."""
    ds = np.linspace(hi / n_scan, hi, n_scan)
    vals = [pred(x) for x in ds]

    def bisect(a: float, b: float, va: bool) -> float:
        while b - a > xtol:
            m = 0.5 * (a + b)
            a, b = (m, b) if pred(m) == va else (a, m)
        return 0.5 * (a + b)

    out, start = [], 0.0 if vals[0] else None
    for k in range(1, n_scan):
        if vals[k] != vals[k - 1]:
            x = bisect(ds[k - 1], ds[k], vals[k - 1])
            if vals[k]:
                start = x
            else:
                out.append((start, x))
    if vals[-1]:
        out.append((start, hi))
    return out


def _com(r: float, alpha: float, com_offset: float | None, d: float) -> np.ndarray:
    off = (0.25 * r if alpha == 0 else 0.0) if com_offset is None else com_offset
    return np.array([d, off])  # offset perpendicular to the radial direction (generic)


def disk_workspace_intervals(
    R: float, r: float, friction_angle: float, com_offset: float | None = None, n_scan: int = 32, xtol: float = 1e-4
) -> dict[str, list[tuple[float, float]]]:
    """Ranges of center distance d where the disk is small-time accessible / locally controllable."""
    hi = 1.05 * (R + r)
    sta = lambda x: accessible(x, R, r, friction_angle, _com(r, friction_angle, com_offset, x))  # noqa: E731
    lc = lambda x: controllability_margin(x, R, r, friction_angle, _com(r, friction_angle, com_offset, x)) > 1e-9  # noqa: E731
    return {"accessible": _intervals(sta, hi, n_scan, xtol), "controllable": _intervals(lc, hi, n_scan, xtol)}


def disk_workspace_radii(R: float, r: float, friction_angle: float, com_offset: float | None = None) -> WorkspaceRadii:
    """(small-time accessible radius, locally controllable radius) of the disk's center, numerically.

    ``com_offset`` is the COM's distance from the disk center (default r/4 when frictionless, 0 otherwise).
    A radius is 0 when the workspace is empty.
    """
    iv = disk_workspace_intervals(R, r, friction_angle, com_offset)
    outer = lambda ivs: max((b for _, b in ivs), default=0.0)  # noqa: E731
    return WorkspaceRadii(outer(iv["accessible"]), outer(iv["controllable"]))


def seed_radii(R: float, r: float, friction_angle: float) -> dict[str, float]:
    """The seed's closed forms, as printed: R + r; (R² − r²)^½; (R² − r² cos α)^½ + r sin α.

    ``controllable_corrected`` uses cos² α (NaN when the square root's argument is negative).
    """
    a = friction_angle
    root = lambda x: float(np.sqrt(x)) if x >= 0 else float("nan")  # noqa: E731
    return {
        "accessible": R + r,
        "controllable_frictionless": root(R**2 - r**2),
        "controllable_printed": root(R**2 - r**2 * np.cos(a)) + r * np.sin(a),
        "controllable_corrected": root(R**2 - r**2 * np.cos(a) ** 2) + r * np.sin(a),
    }
