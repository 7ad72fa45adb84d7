"""One-joint robot pushing a rod (seed §3.4, equations 3–6).

State ``s' = (x_w, y_w, φ_w, θ, ẋ_w, ẏ_w, φ̇_w, θ̇)``.  The manipulator is a thin link through the origin
at angle θ with unit normal n(θ) = (−sin θ, cos θ); the rod (unit mass, radius of gyration ρ) touches it
with its endpoint p = (x_w − r cos φ_w, y_w − r sin φ_w).  Contact manifold: F(q') = n(θ)·p = 0.
Under a normal force u:  ẍ = −u sin θ,  ÿ = u cos θ,  φ̈ = −(r/ρ²) u cos(φ − θ)   (3)–(5), and the robot
acceleration keeping F̈ = 0 satisfies (6), i.e. θ̈ = θ̈_drift + u θ̈_control.
"""

from __future__ import annotations

from typing import NamedTuple
from collections.abc import Callable

import jax
import jax.numpy as jnp
from jax import Array

VectorField = Callable[[Array], Array]


class Rod(NamedTuple):
    """Rod geometry: contact-to-COM distance ``r`` and radius of gyration ``rho`` (> 0)."""

    r: float
    rho: float


def contact_gap(sp: Array, rod: Rod) -> Array:
    """F(q') = cos θ (y − r sin φ) + sin θ (r cos φ − x)."""
    x, y, phi, th = sp[0], sp[1], sp[2], sp[3]
    return jnp.cos(th) * (y - rod.r * jnp.sin(phi)) + jnp.sin(th) * (rod.r * jnp.cos(phi) - x)


def contact_force(sp: Array, thdd: Array, rod: Rod) -> Array:
    """Equation (6): the normal force u produced by robot acceleration ``thdd`` while keeping contact."""
    x, y, phi, th, xd, yd, phid, thd = sp
    r, rho2 = rod.r, rod.rho**2
    sd, cd = jnp.sin(phi - th), jnp.cos(phi - th)
    num = (
        thdd * (-r * cd + x * jnp.cos(th) + y * jnp.sin(th))
        + phid**2 * (-r * sd)
        + thd**2 * (-r * sd - x * jnp.sin(th) + y * jnp.cos(th))
        + phid * thd * (2 * r * sd)
        + thd * xd * (2 * jnp.cos(th))
        + thd * yd * (2 * jnp.sin(th))
    )
    return rho2 * num / (r**2 * cd**2 + rho2)


def theta_acc_split(sp: Array, rod: Rod) -> tuple[Array, Array]:
    """(θ̈_drift, θ̈_control) with θ̈ = θ̈_drift + u θ̈_control, from the affine map (6) θ̈ ↦ u."""
    u0 = contact_force(sp, 0.0, rod)
    slope = contact_force(sp, 1.0, rod) - u0
    return -u0 / slope, 1.0 / slope


def drift_field(rod: Rod) -> VectorField:
    """X0(q', q̇') = (ẋ, ẏ, φ̇, θ̇, 0, 0, 0, θ̈_drift)."""

    def X0(sp: Array) -> Array:
        d, _ = theta_acc_split(sp, rod)
        return jnp.concatenate([sp[4:8], jnp.zeros(3, sp.dtype), d[None]])

    return X0


def control_field(rod: Rod) -> VectorField:
    """X1(q', q̇') = (0, 0, 0, 0, −sin θ, cos θ, −(r/ρ²) cos(φ − θ), θ̈_control)."""

    def X1(sp: Array) -> Array:
        _, c = theta_acc_split(sp, rod)
        th, phi = sp[3], sp[2]
        acc = jnp.stack([-jnp.sin(th), jnp.cos(th), -(rod.r / rod.rho**2) * jnp.cos(phi - th), c])
        return jnp.concatenate([jnp.zeros(4, sp.dtype), acc])

    return X1


def rollout(sp0: Array, us: Array, rod: Rod, dt: float) -> Array:
    """RK4 integration of X0 + u X1 with piecewise-constant force ``us`` (T,); returns (T + 1, 8)."""
    X0, X1 = drift_field(rod), control_field(rod)
    f = lambda s, u: X0(s) + u * X1(s)  # noqa: E731

    def step(s, u):
        k1 = f(s, u)
        k2 = f(s + 0.5 * dt * k1, u)
        k3 = f(s + 0.5 * dt * k2, u)
        k4 = f(s + dt * k3, u)
        s1 = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return s1, s1

    _, traj = jax.lax.scan(step, sp0, us)
    return jnp.concatenate([sp0[None], traj])


#: vmap of :func:`rollout` over initial states and force sequences.
batched_rollout = jax.jit(jax.vmap(rollout, in_axes=(0, 0, None, None)), static_argnums=(2, 3))


def contact_state(theta: Array, ell: Array, phi: Array, thd: Array, phid: Array, vt: Array, rod: Rod) -> Array:
    """A state on the contact manifold with Ḟ = 0.

    The endpoint sits at p = ℓ t(θ) on the link (t = (cos θ, sin θ)); ``vt`` is the COM velocity along t,
    and the normal COM velocity is fixed by Ḟ = n·ṗ − θ̇ t·p = 0, i.e. n·ṗ = θ̇ ℓ.
    """
    t = jnp.stack([jnp.cos(theta), jnp.sin(theta)])
    n = jnp.stack([-jnp.sin(theta), jnp.cos(theta)])
    e = jnp.stack([jnp.cos(phi), jnp.sin(phi)])
    eperp = jnp.stack([-jnp.sin(phi), jnp.cos(phi)])
    c = ell * t + rod.r * e
    # ṗ = ċ − r φ̇ e⊥ ;  n·ṗ = θ̇ ℓ  ⇒  n·ċ = θ̇ ℓ + r φ̇ n·e⊥
    cdot = vt * t + (thd * ell + rod.r * phid * (n @ eperp)) * n
    return jnp.concatenate([c, jnp.stack([phi, theta]), cdot, jnp.stack([phid, thd])])
