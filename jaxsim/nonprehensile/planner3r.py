"""Best-first, switch-minimising path planner for the underactuated 3R robot and time scaling (§4.1).

The passive third link (COM frame q = (x, y, φ)) moves along the velocity fields
X1' = (cos φ, sin φ, 0) (translation along the link) and X2' = (−sin φ, cos φ, τ) (rotation about the
center of percussion, τ = −a/ρ² for a joint at distance a behind the COM and radius of gyration ρ).
Stopping at every switch keeps the passive joint torque zero, so each segment can be time-scaled
independently (Bobrow-style phase-plane integration under the two actuated joints' torque limits).
"""

from __future__ import annotations

import functools
import heapq
from dataclasses import dataclass, field
from typing import NamedTuple
from collections.abc import Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ._x64 import x64


@dataclass(frozen=True)
class Robot3R:
    """Planar 3R arm: base at the origin, θ1 measured from the vertical (+y), θ2, θ3 relative angles."""

    L1: float = 0.30
    L2: float = 0.25
    a: float = 0.08  # passive joint → link-3 COM
    rho: float = 0.07  # link-3 radius of gyration
    l3: float = 0.20  # passive joint → link-3 tip
    m: tuple[float, float, float] = (1.0, 0.8, 0.3)
    tau_max: tuple[float, float] = (4.0, 2.0)
    theta1_lim: tuple[float, float] = (-1.17, 1.17)
    theta2_lim: tuple[float, float] = (0.5, 1.95)

    @property
    def tau(self) -> float:
        """Torque component of f2 = (0, 1, τ) in the link's velocity field X2'."""
        return -self.a / self.rho**2


# ------------------------------------------------------------------------------------ kinematics


def _e(a):
    return jnp.stack([jnp.cos(a), jnp.sin(a)], -1)


def forward(robot: Robot3R, th):
    """Joint angles (…, 3) → link-3 COM configuration q (…, 3)."""
    p1 = jnp.pi / 2 + th[..., 0]
    p2 = p1 + th[..., 1]
    phi = p2 + th[..., 2]
    J = robot.L1 * _e(p1) + robot.L2 * _e(p2)
    c = J + robot.a * _e(phi)
    return jnp.concatenate([c, phi[..., None]], -1)


def inverse(robot: Robot3R, q, xp=jnp):
    """Link-3 configuration (…, 3) → RIGHTY joint angles (θ2 ∈ (0, π)); NaN where out of reach.

    ``xp`` selects the array library (``jax.numpy`` for autodiff, ``numpy`` for the search loop).
    """
    phi = q[..., 2]
    J = q[..., :2] - robot.a * xp.stack([xp.cos(phi), xp.sin(phi)], -1)
    c2 = (xp.sum(J**2, -1) - robot.L1**2 - robot.L2**2) / (2 * robot.L1 * robot.L2)
    th2 = xp.arccos(xp.where(xp.abs(c2) < 1, c2, xp.nan))
    p1 = xp.arctan2(J[..., 1], J[..., 0]) - xp.arctan2(robot.L2 * xp.sin(th2), robot.L1 + robot.L2 * xp.cos(th2))
    wrap = lambda x: (x + xp.pi) % (2 * xp.pi) - xp.pi  # noqa: E731
    return xp.stack([wrap(p1 - xp.pi / 2), th2, wrap(phi - p1 - th2)], -1)


def link_segments(robot: Robot3R, th) -> np.ndarray:
    """Segments (…, 3, 2, 2) of the three links: base→elbow, elbow→joint 3, joint 3→tip."""
    p1 = np.pi / 2 + th[..., 0]
    p2 = p1 + th[..., 1]
    phi = p2 + th[..., 2]
    e = lambda a: np.stack([np.cos(a), np.sin(a)], -1)  # noqa: E731
    E = robot.L1 * e(p1)
    J = E + robot.L2 * e(p2)
    T = J + robot.l3 * e(phi)
    origin = np.zeros_like(E)
    return np.stack([np.stack([origin, E], -2), np.stack([E, J], -2), np.stack([J, T], -2)], -3)


# ----------------------------------------------------------------------------- motion primitives


def flow(robot: Robot3R, q, prim, t):
    """Exact flow of ±X1' (prim 0/1) or ±X2' (prim 2/3) for time t ≥ 0; broadcasts over q and t."""
    x, y, phi = q[..., 0], q[..., 1], q[..., 2]
    sign = np.where(np.asarray(prim) % 2 == 0, 1.0, -1.0)
    st = sign * t
    trans = np.stack([x + st * np.cos(phi), y + st * np.sin(phi), phi + 0 * st], -1)
    w = robot.tau
    ph = phi + w * st
    rot = np.stack([x + (np.cos(ph) - np.cos(phi)) / w, y + (np.sin(ph) - np.sin(phi)) / w, ph], -1)
    return np.where((np.asarray(prim) < 2)[..., None], trans, rot)


# ------------------------------------------------------------------------------------- collision


def grow(polygon: np.ndarray, margin: float, n_arc: int = 6) -> np.ndarray:
    """Polygon grown by ``margin`` (Minkowski sum with a disk, arcs sampled), for plotting."""
    P = np.asarray(polygon, float)
    out = []
    for i in range(len(P)):
        a, b, c = P[i - 1], P[i], P[(i + 1) % len(P)]
        n1 = np.array([(b - a)[1], -(b - a)[0]]) / np.linalg.norm(b - a)
        n2 = np.array([(c - b)[1], -(c - b)[0]]) / np.linalg.norm(c - b)
        a1, a2 = np.arctan2(n1[1], n1[0]), np.arctan2(n2[1], n2[0])
        a2 = a1 + (a2 - a1) % (2 * np.pi)
        for ang in np.linspace(a1, a2, n_arc):
            out.append(b + margin * np.array([np.cos(ang), np.sin(ang)]))
    return np.array(out)


def _seg_seg_dist(A, B, C, D):
    """Distance between segments AB and CD (broadcast arrays of 2-vectors)."""

    def pt_seg(P, U, V):
        d = V - U
        t = np.clip(np.sum((P - U) * d, -1) / np.maximum(np.sum(d * d, -1), 1e-18), 0, 1)
        return np.linalg.norm(P - (U + t[..., None] * d), axis=-1)

    cross = lambda u, v: u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]  # noqa: E731
    d1, d2 = cross(B - A, C - A), cross(B - A, D - A)
    d3, d4 = cross(D - C, A - C), cross(D - C, B - C)
    inter = (d1 * d2 < 0) & (d3 * d4 < 0)
    m = np.minimum(np.minimum(pt_seg(A, C, D), pt_seg(B, C, D)), np.minimum(pt_seg(C, A, B), pt_seg(D, A, B)))
    return np.where(inter, 0.0, m)


def _edges(obstacles: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stack the edges of convex CCW polygons, padded to a common count: (O, V, 2) starts, ends, mask."""
    V = max(len(P) for P in obstacles)
    C = np.zeros((len(obstacles), V, 2))
    D = np.zeros_like(C)
    mask = np.zeros((len(obstacles), V), bool)
    for i, P in enumerate(obstacles):
        P = np.asarray(P, float)
        C[i, : len(P)], D[i, : len(P)], mask[i, : len(P)] = P, np.roll(P, -1, 0), True
        C[i, len(P):], D[i, len(P):] = P[0], P[0]
    return C, D, mask


def collides(segments: np.ndarray, obstacles: Sequence[np.ndarray], margin: float) -> np.ndarray:
    """Whether each configuration's links come within ``margin`` of a convex CCW polygon (…,) bool."""
    if len(obstacles) == 0:
        return np.zeros(segments.shape[:-3], bool)
    C, D, mask = _edges(obstacles)
    A = segments[..., :, None, None, 0, :]  # (…, 3, 1, 1, 2)
    B = segments[..., :, None, None, 1, :]
    dist = np.where(mask, _seg_seg_dist(A, B, C, D), np.inf).min((-1, -2))  # (…, 3)
    ends = segments.reshape(*segments.shape[:-3], -1, 1, 1, 2)  # (…, 6, 1, 1, 2)
    cr = (D - C)[..., 0] * (ends[..., 1] - C[..., 1]) - (D - C)[..., 1] * (ends[..., 0] - C[..., 0])
    inside = np.all((cr > 0) | ~mask, -1).any((-1, -2))
    return (dist < margin).any(-1) | inside


# ---------------------------------------------------------------------------------------- search


class Segment(NamedTuple):
    prim: int  # 0: +X1', 1: −X1', 2: +X2', 3: −X2'
    q0: np.ndarray
    length: float  # field time


@dataclass
class PlanResult:
    segments: list[Segment]
    expanded: int
    success: bool
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def switches(self) -> int:
        return max(len(self.segments) - 1, 0)


def _free(robot: Robot3R, q: np.ndarray, obstacles, margin: float) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        th = inverse(robot, np.asarray(q), xp=np)
    ok = np.isfinite(th).all(-1)
    th = np.nan_to_num(th)
    lo1, hi1 = robot.theta1_lim
    lo2, hi2 = robot.theta2_lim
    ok &= (th[..., 0] > lo1) & (th[..., 0] < hi1) & (th[..., 1] > lo2) & (th[..., 1] < hi2)
    return ok & ~collides(link_segments(robot, th), obstacles, margin)


def plan(
    robot: Robot3R,
    q_init: np.ndarray,
    q_goal: np.ndarray,
    obstacles: Sequence[np.ndarray],
    margin: float = 0.02,
    step: float = 0.02,
    rot_step: float = 0.15,
    cell: tuple[float, float] = (0.015, 0.075),
    goal_tol: tuple[float, float] = (0.02, 0.1),
    n_sub: int = 3,
    max_expansions: int = 200_000,
    batch: int = 8,
) -> PlanResult:
    """Best-first search over ±X1', ±X2' steps; OPEN ordered by (switches, distance to goal).

    A step is kept when all ``n_sub`` intermediate configurations respect the joint limits and are
    collision-free w.r.t. the obstacles grown by ``margin``; each grid cell of (x, y, φ) is entered once.

    Up to ``batch`` nodes are expanded together: the head of OPEN and the following nodes *with the same
    number of switches* (so OPEN's primary order is kept), their 4 × ``n_sub`` flows and the inverse
    kinematics / joint-limit / collision checks evaluated as one array operation.  ``batch=1`` is the
    plain one-node-at-a-time best-first search.
    """
    q_init, q_goal = np.asarray(q_init, float), np.asarray(q_goal, float)
    dts = np.array([step, step, rot_step / abs(robot.tau), rot_step / abs(robot.tau)])
    prims = np.arange(4)
    fr = (np.arange(1, n_sub + 1) / n_sub)[None, :]  # (1, n_sub)

    def key(q):
        return (round(q[0] / cell[0]), round(q[1] / cell[0]), round(((q[2] + np.pi) % (2 * np.pi)) / cell[1]))

    def h(q):
        dphi = (q[2] - q_goal[2] + np.pi) % (2 * np.pi) - np.pi
        return float(np.hypot(*(q[:2] - q_goal[:2])) / goal_tol[0] + abs(dphi) / goal_tol[1])

    def at_goal(q):
        dphi = abs((q[2] - q_goal[2] + np.pi) % (2 * np.pi) - np.pi)
        return np.hypot(*(q[:2] - q_goal[:2])) < goal_tol[0] and dphi < goal_tol[1]

    nodes = [(q_init, -1, -1, 0)]  # (q, prim, parent, switches)
    seen = {key(q_init)}
    openl = [(0, h(q_init), 0)]
    expanded, goal_node = 0, None
    while openl and expanded < max_expansions and goal_node is None:
        head = [heapq.heappop(openl)]
        while openl and len(head) < min(batch, max_expansions - expanded) and openl[0][0] == head[0][0]:
            head.append(heapq.heappop(openl))
        idx = [e[2] for e in head]
        Q = np.array([nodes[i][0] for i in idx])  # (B, 3)
        expanded += len(idx)
        goal = [at_goal(q) for q in Q]
        if any(goal):
            goal_node = idx[goal.index(True)]
            break
        sub = flow(robot, Q[:, None, None, :], prims[None, :, None], (dts[:, None] * fr)[None])  # (B, 4, n_sub, 3)
        ok = _free(robot, sub, obstacles, margin).all(-1)  # (B, 4)
        for b, i in enumerate(idx):
            prim, sw = nodes[i][1], nodes[i][3]
            for p in np.nonzero(ok[b])[0]:
                qn = sub[b, p, -1]
                k = key(qn)
                if k in seen:
                    continue
                seen.add(k)
                swn = sw + (prim >= 0 and p != prim)
                nodes.append((qn, int(p), i, swn))
                heapq.heappush(openl, (swn, h(qn), len(nodes) - 1))
    if goal_node is None:
        return PlanResult([], expanded, False)
    chain = []
    j = goal_node
    while j >= 0:
        chain.append(j)
        j = nodes[j][2]
    chain.reverse()
    path = np.array([nodes[j][0] for j in chain])
    segments: list[Segment] = []
    for j in chain[1:]:
        q, p, parent, _ = nodes[j]
        if segments and segments[-1].prim == p:
            s = segments[-1]
            segments[-1] = Segment(p, s.q0, s.length + dts[p])
        else:
            segments.append(Segment(int(p), nodes[parent][0], float(dts[p])))
    return PlanResult(segments, expanded, True, path)


# -------------------------------------------------------------------------- dynamics and scaling


def _kinetic(robot: Robot3R, th, thd):
    """Kinetic energy of the arm: links 1, 2 uniform rods, link 3 mass m3 and radius of gyration ρ."""
    m1, m2, m3 = robot.m

    def pts(t):
        p1 = jnp.pi / 2 + t[0]
        p2 = p1 + t[1]
        phi = p2 + t[2]
        E = robot.L1 * _e(p1)
        J = E + robot.L2 * _e(p2)
        return jnp.stack([0.5 * robot.L1 * _e(p1), E + 0.5 * robot.L2 * _e(p2), J + robot.a * _e(phi)])

    _, v = jax.jvp(pts, (th,), (thd,))
    w = jnp.cumsum(thd)
    inertia = jnp.array([m1 * robot.L1**2 / 12, m2 * robot.L2**2 / 12, m3 * robot.rho**2])
    return 0.5 * (m1 * v[0] @ v[0] + m2 * v[1] @ v[1] + m3 * v[2] @ v[2]) + 0.5 * jnp.sum(inertia * w**2)


def inverse_dynamics(robot: Robot3R, th, thd, thdd):
    """Joint torques M(Θ)Θ̈ + C(Θ, Θ̇)Θ̇ from the Lagrangian (no gravity: horizontal plane)."""
    dT_dthd = lambda t, td: jax.grad(_kinetic, argnums=2)(robot, t, td)  # noqa: E731
    # d/dt ∂T/∂Θ̇ = ∂²T/∂Θ̇∂Θ̇ Θ̈ + ∂²T/∂Θ̇∂Θ Θ̇
    _, a = jax.jvp(lambda td: dT_dthd(th, td), (thd,), (thdd,))
    _, b = jax.jvp(lambda t: dT_dthd(t, thd), (th,), (thd,))
    return a + b - jax.grad(_kinetic, argnums=1)(robot, th, thd)


@x64
def segment_coefficients(robot: Robot3R, seg: Segment, n: int = 200):
    """Sample s ∈ [0, S]; return s, Θ(s), and m(s), c(s) with τ = m(s) s̈ + c(s) ṡ² (each (n, 3))."""
    s = jnp.linspace(0.0, seg.length, n)
    th, m, c = _coefficients(robot, jnp.asarray(seg.prim), jnp.asarray(seg.q0, jnp.float64), s)
    return np.asarray(s), np.asarray(th), np.asarray(m), np.asarray(c)


@functools.partial(jax.jit, static_argnums=0)
def _coefficients(robot: Robot3R, prim, q0, s):
    sign = jnp.where(prim % 2 == 0, 1.0, -1.0)

    def path(si):
        x, y, phi = q0
        trans = jnp.stack([x + sign * si * jnp.cos(phi), y + sign * si * jnp.sin(phi), phi])
        w = robot.tau
        ph = phi + w * sign * si
        rot = jnp.stack([x + (jnp.cos(ph) - jnp.cos(phi)) / w, y + (jnp.sin(ph) - jnp.sin(phi)) / w, ph])
        return inverse(robot, jnp.where(prim < 2, trans, rot))

    def coeff(si):
        th, d1 = jax.jvp(path, (si,), (jnp.ones_like(si),))
        d2 = jax.jvp(lambda x: jax.jvp(path, (x,), (jnp.ones_like(x),))[1], (si,), (jnp.ones_like(si),))[1]
        m = inverse_dynamics(robot, th, jnp.zeros(3), d1)
        c = inverse_dynamics(robot, th, d1, d2)
        return th, m, c

    return jax.vmap(coeff)(s)


def _accel_bounds(m, c, x, tau_max):
    """Bounds L ≤ s̈ ≤ U from |m_i s̈ + c_i x| ≤ τmax_i (arrays over samples × joints)."""
    eps = 1e-12
    cx = c * x[..., None]
    lo = jnp.where(m > eps, (-tau_max - cx) / m, jnp.where(m < -eps, (tau_max - cx) / m, -jnp.inf))
    hi = jnp.where(m > eps, (tau_max - cx) / m, jnp.where(m < -eps, (-tau_max - cx) / m, jnp.inf))
    feas = jnp.all((jnp.abs(m) > eps) | (jnp.abs(c * x[..., None]) <= tau_max), -1)
    return lo.max(-1), hi.min(-1), feas


@x64
def time_scale(m: np.ndarray, c: np.ndarray, ds: float, tau_max: np.ndarray, n_bisect: int = 60):
    """See :func:`_time_scale`."""
    x, T = _time_scale(jnp.asarray(m), jnp.asarray(c), jnp.asarray(ds), jnp.asarray(tau_max), n_bisect)
    return np.asarray(x), float(T)


@functools.partial(jax.jit, static_argnums=4)
def _time_scale(m, c, ds, tau_max, n_bisect):
    """Time-optimal rest-to-rest scaling along a path (Bobrow-style, discretised phase plane x = ṡ²).

    ``m``, ``c`` (n, k) are the actuated joints' coefficients.  Maximum velocity curve by bisection on
    x; forward integration with the largest acceleration U and backward integration with the largest
    deceleration L (both clipped to the curve) via ``lax.scan``; the profile is their minimum.
    Returns (x (n,), total time).
    """
    tm = tau_max

    def ok(x):
        lo, hi, feas = _accel_bounds(m, c, x, tm)
        return feas & (lo <= hi)

    def bis(lh, _):
        lo, hi = lh
        mid = 0.5 * (lo + hi)
        good = ok(mid)
        return (jnp.where(good, mid, lo), jnp.where(good, hi, mid)), None

    (mvc, _), _ = jax.lax.scan(bis, (jnp.zeros(m.shape[0]), jnp.full(m.shape[0], 1e6)), None, length=n_bisect)

    def fwd(x, k):
        _, hi, _ = _accel_bounds(m[k][None], c[k][None], x[None], tm)
        xn = jnp.minimum(jnp.maximum(x + 2 * ds * hi[0], 0.0), mvc[k + 1])
        return xn, xn

    def bwd(x, k):
        lo, _, _ = _accel_bounds(m[k][None], c[k][None], x[None], tm)
        xp = jnp.minimum(jnp.maximum(x - 2 * ds * lo[0], 0.0), mvc[k - 1])
        return xp, xp

    n = m.shape[0]
    _, xf = jax.lax.scan(fwd, jnp.array(0.0), jnp.arange(n - 1))
    _, xb = jax.lax.scan(bwd, jnp.array(0.0), jnp.arange(n - 1, 0, -1))
    xf = jnp.concatenate([jnp.zeros(1), xf])
    xb = jnp.concatenate([xb[::-1], jnp.zeros(1)])
    x = jnp.minimum(xf, xb)
    v = jnp.sqrt(x)
    T = jnp.sum(2 * ds / jnp.maximum(v[1:] + v[:-1], 1e-12))
    return x, T


def time_scale_plan(robot: Robot3R, result: PlanResult, n: int = 200) -> list[dict]:
    """Time-scale every segment of a plan; returns per-segment dicts (s, Θ, x = ṡ², T, m, c)."""
    out = []
    for seg in result.segments:
        s, th, m, c = segment_coefficients(robot, seg, n)
        x, T = time_scale(m[:, :2], c[:, :2], float(s[1] - s[0]), np.array(robot.tau_max))
        ds = float(s[1] - s[0])
        sdd = np.diff(x) / (2 * ds)  # the profile's own s̈ on each interval (x linear in s there)
        tau = m[:-1, :2] * sdd[:, None] + c[:-1, :2] * x[:-1, None]
        ratio = float(np.max(np.abs(tau) / np.array(robot.tau_max))) if len(sdd) else 0.0
        out.append({"s": s, "theta": th, "x": x, "T": T, "m": m, "c": c, "prim": seg.prim, "max_torque_ratio": ratio})
    return out


# ------------------------------------------------------------------- Proposition 6: path following


def link_fields(robot: Robot3R):
    """The passive link's velocity fields X1', X2' on (x, y, φ) (as JAX callables, for brackets)."""
    w = robot.tau
    X1 = lambda q: jnp.stack([jnp.cos(q[2]), jnp.sin(q[2]), 0.0 * q[2]])  # noqa: E731
    X2 = lambda q: jnp.stack([-jnp.sin(q[2]), jnp.cos(q[2]), w + 0.0 * q[2]])  # noqa: E731
    return X1, X2


def follow_path(robot: Robot3R, q_path: np.ndarray, n_sub: int = 4) -> np.ndarray:
    """Track a link-3 path (from the fully actuated robot R_A) using only ±X1', ±X2' motions (R_U).

    For every waypoint q_k → q_{k+1} solve Δ = a X1'(q) + b X2'(q) + c [X1', X2'](q) at the current q,
    with [X1', X2'](q) = τ (sin φ, −cos φ, 0), and execute a·X1', b·X2' and the commutator
    ε X1', ε X2', −ε X1', −ε X2' (net ε² [X1', X2'] + O(ε³), ε = |c|^½; X1' and X2' swapped when c < 0),
    all as exact flows.  Feedback from the actual q keeps errors from accumulating, and the excursions
    are O(|Δ|^½), so the R_U motion converges to the R_A path as the waypoint spacing shrinks (Prop. 6).
    Returns the visited configurations (sampled with ``n_sub`` points per primitive).
    """
    q_path = np.asarray(q_path, float)
    w = robot.tau
    fr = np.arange(1, n_sub + 1) / n_sub
    q = q_path[0].copy()
    out = [q[None]]

    def move(q, prim, t):
        pts = flow(robot, q[None], np.full(n_sub, prim), t * fr)
        out.append(pts)
        return pts[-1]

    for target in q_path[1:]:
        d = target - q
        d[2] = (d[2] + np.pi) % (2 * np.pi) - np.pi
        c, s = np.cos(q[2]), np.sin(q[2])
        M = np.array([[c, -s, w * s], [s, c, -w * c], [0.0, w, 0.0]])  # columns X1', X2', [X1', X2']
        a, b, cc = np.linalg.solve(M, d)
        q = move(q, 0 if a >= 0 else 1, abs(a))
        q = move(q, 2 if b >= 0 else 3, abs(b))
        eps = np.sqrt(abs(cc))
        order = (0, 2, 1, 3) if cc >= 0 else (2, 0, 3, 1)
        for p in order:
            q = move(q, p, eps)
    return np.concatenate(out)
