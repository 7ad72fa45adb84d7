"""Dynamic pushing and thruster geometry: positive spanning, friction cones, Propositions 2, 4 and 5.

Wrenches are body-frame ``(f_x, f_y, τ)`` with the COM at the origin (unit radius of gyration).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from scipy.optimize import linprog



def positively_spans(W: np.ndarray, tol: float = 1e-9) -> bool:
    """True when the rows of ``W`` (m, d) positively span R^d.

    Equivalent to: rank d and some strictly positive combination vanishes (Σ λ_i w_i = 0, λ ≥ 1), which
    is an LP feasibility problem.
    """
    W = np.asarray(W, dtype=float)
    if W.shape[0] == 0 or np.linalg.matrix_rank(W, tol=tol * max(1.0, np.abs(W).max())) < W.shape[1]:
        return False
    res = linprog(np.zeros(W.shape[0]), A_eq=W.T, b_eq=np.zeros(W.shape[1]), bounds=[(1, None)] * W.shape[0])
    return bool(res.status == 0)


def plane_positively_spans(W: np.ndarray, tol: float = 1e-9) -> bool:
    """True when the rows of ``W`` span a 2-D subspace (a plane P) and positively span P."""
    W = np.asarray(W, dtype=float)
    u, s, vt = np.linalg.svd(W, full_matrices=False)
    if np.sum(s > tol * s[0]) != 2:
        return False
    return positively_spans(W @ vt[:2].T, tol)


def concurrent_point(points: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares common point of the lines ``p_i + t d_i``; returns (point, RMS distance to lines)."""
    d = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    P = np.eye(2)[None] - d[:, :, None] * d[:, None, :]  # projectors onto the line normals
    A, b = P.sum(0), np.einsum("nij,nj->i", P, points)
    c = np.linalg.lstsq(A, b, rcond=None)[0]
    res = np.einsum("nij,nj->ni", P, c[None] - points)
    return c, float(np.sqrt(np.mean(np.sum(res**2, axis=1))))


# ------------------------------------------------------------------------------------------ bodies


class Boundary(NamedTuple):
    """Sampled perimeter Γ: points, inward unit normals (body frame, COM at the origin)."""

    points: np.ndarray
    normals: np.ndarray


def polygon_boundary(vertices: np.ndarray, com: np.ndarray, n_per_edge: int = 50) -> Boundary:
    """Sample the edges of a convex CCW polygon (open edges, vertices excluded) relative to ``com``."""
    V = np.asarray(vertices, float) - np.asarray(com, float)
    t = (np.arange(n_per_edge) + 0.5) / n_per_edge
    A, B = V, np.roll(V, -1, axis=0)
    pts = A[:, None] + t[None, :, None] * (B - A)[:, None]
    e = (B - A) / np.linalg.norm(B - A, axis=1, keepdims=True)
    inward = np.stack([-e[:, 1], e[:, 0]], axis=1)  # left normal of a CCW edge
    return Boundary(pts.reshape(-1, 2), np.repeat(inward, n_per_edge, axis=0))


def curve_boundary(radius_fn, com: np.ndarray, n: int = 720) -> Boundary:
    """Sample a star-shaped closed curve ρ(ψ)(cos ψ, sin ψ) (``radius_fn`` vectorised) relative to ``com``."""
    psi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rho = radius_fn(psi)
    drho = np.gradient(np.concatenate([rho[-1:], rho, rho[:1]]), psi[1] - psi[0])[1:-1]
    pts = np.stack([rho * np.cos(psi), rho * np.sin(psi)], 1)
    tangent = np.stack([drho * np.cos(psi) - rho * np.sin(psi), drho * np.sin(psi) + rho * np.cos(psi)], 1)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    inward = np.stack([-tangent[:, 1], tangent[:, 0]], 1)  # CCW curve: left normal points inside
    return Boundary(pts - np.asarray(com, float), inward)


def cone_edges(normals: np.ndarray, mu: float) -> np.ndarray:
    """The two edge directions of each friction cone (half-angle atan μ), shape (m, 2, 2)."""
    a = np.arctan(mu)
    c, s = np.cos(a), np.sin(a)
    rot = lambda th_s: np.stack([c * normals[:, 0] - th_s * normals[:, 1], th_s * normals[:, 0] + c * normals[:, 1]], 1)  # noqa: E731
    return np.stack([rot(s), rot(-s)], axis=1)


def contact_wrenches(boundary: Boundary, mu: float) -> np.ndarray:
    """Wrenches of the friction-cone edges (or the normals if μ = 0) at every sampled contact, (m·k, 3)."""
    dirs = boundary.normals[:, None] if mu == 0 else cone_edges(boundary.normals, mu)
    pts = np.broadcast_to(boundary.points[:, None], dirs.shape)
    tau = pts[..., 0] * dirs[..., 1] - pts[..., 1] * dirs[..., 0]  # as body.point_wrench, in float64
    return np.concatenate([dirs, tau[..., None]], -1).reshape(-1, 3)


def two_sided_torque_points(boundary: Boundary, mu: float, tol: float = 1e-12) -> np.ndarray:
    """Indices of contacts whose friction cone holds forces of both torque signs (Proposition 4).

    Such a contact acts as two thrusters with τ1 > 0 > τ2, controllable by Proposition 2.
    """
    if mu == 0:
        return np.zeros(0, dtype=int)
    W = contact_wrenches(boundary, mu).reshape(-1, 2, 3)
    tau = W[:, :, 2]
    return np.nonzero((tau.max(1) > tol) & (tau.min(1) < -tol))[0]


def radius_critical_points(boundary: Boundary) -> np.ndarray:
    """Indices where the sampled radius function r(s) = |Γ(s)| has a discrete local extremum."""
    r = np.linalg.norm(boundary.points, axis=1)
    prev, nxt = np.roll(r, 1), np.roll(r, -1)
    return np.nonzero(((r <= prev) & (r <= nxt)) | ((r >= prev) & (r >= nxt)))[0]


# ------------------------------------------------------------------------ two-thruster steering


def angular_velocity_monotone(F: np.ndarray, key: jax.Array, n_traj: int = 64, steps: int = 200) -> bool:
    """Sample U1-controls (one unit thruster or none per step) and report whether φ̇ never decreases."""
    from .body import batched_rollout, hovercraft_inputs

    n = F.shape[0]
    idx = jax.random.randint(key, (n_traj, steps), 0, n + 1)
    us = hovercraft_inputs(idx, n)
    traj = batched_rollout(jnp.zeros((n_traj, 6)), us, jnp.asarray(F, jnp.float32), 0.02)
    return bool(jnp.all(jnp.diff(traj[:, :, 5], axis=1) >= -1e-6))
