"""Planar rigid body in zero gravity, the control system (1) of the seed.

State ``s = (q, q̇) = (x_w, y_w, φ_w, ẋ_w, ẏ_w, φ̇_w) ∈ TC``; unit mass and unit radius of gyration.

    (q̇, q̈) = X0(s) + Σ_i u_i X_i(s),
    X0(s) = (ẋ, ẏ, φ̇, 0, 0, 0),
    X_i(s) = (0, 0, 0, f_xi cos φ − f_yi sin φ, f_xi sin φ + f_yi cos φ, τ_i),

with ``f_i = (f_xi, f_yi, τ_i)`` a body-fixed force/torque.  The hovercraft (control set U1), dynamic
pushing (forces realisable at the perimeter) and the 3R robot's passive link (U3 = [-1, 1]^2 with
f1 = (1, 0, 0), f2 = (0, 1, τ)) differ only in which ``u`` and ``F = (f_1 … f_n)`` are admissible.
"""

from __future__ import annotations

from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

VectorField = Callable[[Array], Array]


def drift(s: Array) -> Array:
    """Drift X0(q, q̇) = (q̇, 0)."""
    return jnp.concatenate([s[3:6], jnp.zeros_like(s[3:6])])


def control_field(f: Array) -> VectorField:
    """Control field X_i of a body-fixed wrench ``f = (f_x, f_y, τ)`` (force rotated into Σ_w)."""
    f_const = f if isinstance(f, jax.core.Tracer) else np.asarray(f, dtype=float)

    def X(s: Array) -> Array:
        f = jnp.asarray(f_const, dtype=s.dtype)
        c, sn = jnp.cos(s[2]), jnp.sin(s[2])
        acc = jnp.stack([f[0] * c - f[1] * sn, f[0] * sn + f[1] * c, f[2] * jnp.ones_like(c)])
        return jnp.concatenate([jnp.zeros_like(acc), acc])

    return X


def dynamics(s: Array, u: Array, F: Array) -> Array:
    """Right-hand side X0(s) + Σ u_i X_i(s) for wrenches ``F`` of shape (n, 3) and inputs ``u`` (n,)."""
    w = jnp.asarray(u) @ jnp.asarray(F)  # body-frame net wrench (f_x, f_y, τ)
    return drift(s) + control_field(w)(s)


def rk4_step(f: Callable[[Array, Array], Array], s: Array, u: Array, dt: float) -> Array:
    """One classical Runge–Kutta step of ṡ = f(s, u) with ``u`` held constant."""
    k1 = f(s, u)
    k2 = f(s + 0.5 * dt * k1, u)
    k3 = f(s + 0.5 * dt * k2, u)
    k4 = f(s + dt * k3, u)
    return s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def rollout(s0: Array, us: Array, F: Array, dt: float) -> Array:
    """Integrate (1) under piecewise-constant inputs ``us`` (T, n); returns states (T + 1, 6)."""

    def step(s, u):
        s1 = rk4_step(lambda x, v: dynamics(x, v, F), s, u, dt)
        return s1, s1

    _, traj = jax.lax.scan(step, s0, us)
    return jnp.concatenate([s0[None], traj])


#: ``batched_rollout(S0 (B, 6), US (B, T, n), F, dt) -> (B, T + 1, 6)``: vmap over states and inputs.
batched_rollout = jax.jit(jax.vmap(rollout, in_axes=(0, 0, None, None)), static_argnums=3)


def hovercraft_inputs(active: Array, n: int) -> Array:
    """Map thruster indices in {0 (all off), 1 … n} to control vectors of U1 (one-hot, unit thrust)."""
    return jax.nn.one_hot(jnp.asarray(active) - 1, n)


def box_inputs(u: Array) -> Array:
    """Project inputs onto U3 = [-1, 1]^n (underactuated robot)."""
    return jnp.clip(u, -1.0, 1.0)


def passive_link_wrenches(tau: float) -> Array:
    """The 3R robot's passive link: f1 = (1, 0, 0) (along the link, through the COM), f2 = (0, 1, τ)."""
    return jnp.array([[1.0, 0.0, 0.0], [0.0, 1.0, tau]])


def point_wrench(point: Array, direction: Array) -> Array:
    """Body-frame wrench (f_x, f_y, τ) of a force ``direction`` applied at ``point`` (COM at origin)."""
    point, direction = jnp.asarray(point), jnp.asarray(direction)
    tau = point[..., 0] * direction[..., 1] - point[..., 1] * direction[..., 0]
    return jnp.concatenate([direction, tau[..., None]], axis=-1)
