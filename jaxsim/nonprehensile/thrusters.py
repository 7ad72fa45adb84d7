"""Two-thruster hovercraft (Proposition 2): a numerical certificate of controllability on Z.

Thrusters are body-fixed unilateral wrenches f_1, f_2 = (f_x, f_y, τ); control set U1 (one thruster at
full thrust at a time).  A maneuver is a sequence of phases with thrusters 1, 2, 1, 2, … and durations t.

Certificate (sufficiency half of Prop. 2), built in three steps:

1. *Velocity rest-to-rest* (k phases): Levenberg–Marquardt on the durations (t_i ≥ t_min, softplus) for
   final velocity (ẋ, ẏ, φ̇) = 0 from rest; many random starts, ``vmap``-ed, one compilation.
2. *Loop by time reversal*: the system is reversible with the same controls (q̃(t) = q(T − t) has the same
   q̈ = R(φ) f_i), so the phases in reverse order bring the body back from rest at g to rest at the start.
   The 2k-phase loop is then polished by Gauss–Newton (minimum-norm steps) on the 6-D endpoint map.
3. *Rank*: the Jacobian (exact, ``jacfwd``) of the 6-D endpoint w.r.t. the 2k durations has rank 6.

A loop with a submersive endpoint map means the states reachable from rest (at time ≈ T) contain a
neighbourhood of that rest state in TC; by SE(2)-equivariance of system (1) the same holds at every rest
state, so the rest states reachable from rest form an open and closed subset of the connected Z ≅ SE(2),
i.e. all of Z (and by reversibility every state near Z can return to Z).  Same-sign or zero torques make
step 1 impossible: φ̇(T) = Σ τ_i t_i ≥ t_min Σ_i |τ_i| ≠ 0 (the necessity half).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ._x64 import x64


def _endpoint(t, F, idx, n_sub: int):
    """State reached from rest at the origin after phases (durations t, thruster indices idx); RK4."""

    def phase(s, ti_i):
        ti, i = ti_i
        f = F[i]
        dt = ti / n_sub

        def rhs(s):
            c, sn = jnp.cos(s[2]), jnp.sin(s[2])
            return jnp.concatenate([s[3:], jnp.stack([f[0] * c - f[1] * sn, f[0] * sn + f[1] * c, f[2]])])

        def step(s, _):
            k1 = rhs(s)
            k2 = rhs(s + 0.5 * dt * k1)
            k3 = rhs(s + 0.5 * dt * k2)
            k4 = rhs(s + dt * k3)
            return s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), None

        return jax.lax.scan(step, s, None, length=n_sub)[0], None

    return jax.lax.scan(phase, jnp.zeros(6, t.dtype), (t, idx))[0]


class LoopCertificate(NamedTuple):
    found: bool
    velocity_residual: float  # best |(ẋ, ẏ, φ̇)(T)| of step 1 over all starts
    durations: np.ndarray  # the 2k loop durations
    closure: float  # |endpoint(loop)| (6-D)
    singular_values: np.ndarray  # of the 6 × 2k endpoint Jacobian


@functools.partial(jax.jit, static_argnums=(2, 3, 4, 5))
def _search(F, z0, k: int, iters: int, n_sub: int, t_min: float):
    idx = jnp.arange(k) % 2
    tfun = lambda z: t_min + jax.nn.softplus(z)  # noqa: E731
    res = lambda z: _endpoint(tfun(z), F, idx, n_sub)[3:]  # noqa: E731

    def lm(z):
        def it(carry, _):
            z, lam = carry
            r, J = res(z), jax.jacfwd(res)(z)
            dz = -jnp.linalg.solve(J.T @ J + lam * jnp.eye(k), J.T @ r)
            better = jnp.sum(res(z + dz) ** 2) < jnp.sum(r**2)
            return (jnp.where(better, z + dz, z), jnp.where(better, lam * 0.3, lam * 10.0)), None

        z, _ = jax.lax.scan(it, (z, jnp.asarray(1e-2, z.dtype)), None, length=iters)[0]
        return tfun(z), jnp.linalg.norm(res(z))

    return jax.vmap(lm)(z0)


@functools.partial(jax.jit, static_argnums=(2, 3))
def _polish(F, t, n_sub: int, iters: int):
    k2 = t.shape[0]
    idx = jnp.concatenate([jnp.arange(k2 // 2) % 2, (jnp.arange(k2 // 2) % 2)[::-1]])
    f = lambda tt: _endpoint(tt, F, idx, n_sub)  # noqa: E731

    def gn(t, _):
        J = jax.jacfwd(f)(t)
        return t - jnp.linalg.pinv(J) @ f(t), None

    t = jax.lax.scan(gn, t, None, length=iters)[0]
    return t, f(t), jnp.linalg.svd(jax.jacfwd(f)(t), compute_uv=False)


@x64
def two_thruster_certificate(
    F: np.ndarray, k: int = 4, n_starts: int = 32, iters: int = 60, n_sub: int = 8, t_min: float = 0.1, seed: int = 0,
    tol: float = 1e-9,
) -> LoopCertificate:
    """Search for a rank-6 rest-to-rest loop of thruster pair ``F`` (2, 3); see the module docstring."""
    F = jnp.asarray(F, jnp.float64)
    z0 = jax.random.normal(jax.random.PRNGKey(seed), (n_starts, k), jnp.float64)
    T, R = _search(F, z0, k, iters, n_sub, t_min)
    j = int(jnp.argmin(R))
    best = float(R[j])
    if not best < tol:
        return LoopCertificate(False, best, np.zeros(0), float("nan"), np.zeros(0))
    loop = jnp.concatenate([T[j], T[j][::-1]])
    t, end, sv = _polish(F, loop, n_sub, 8)
    t, end, sv = np.asarray(t), np.asarray(end), np.asarray(sv)
    ok = bool(np.all(t > 0) and np.abs(end).max() < 1e-9 and sv[-1] > 1e-6 * sv[0])
    return LoopCertificate(ok, best, t, float(np.abs(end).max()), sv)
