"""Trajectory optimisation for the one-joint robot: roll (pivot) the rod, then throw it (§4.2).

Robot motion θ(t) is a C² cubic spline on [0, T1]: its acceleration is piecewise linear through knot
values a_0 … a_K (θ(0) = θ0, θ̇(0) = 0).  Rolling phase: the rod's endpoint sticks at distance ℓ along
the link, p = ℓ t(θ); the rod pivots there, c = p + r e(φ), with
    (ρ² + r²) φ̈ = −r e(φ) × p̈,   contact force f = c̈ (unit mass),
subject to the friction cone f·n ≥ 0, |f·t| ≤ μ f·n, and |θ̈| ≤ a_max.  At T1 the rod is released and
drifts (zero gravity) until T; the goal is its configuration (x, y, φ) at T.  Solved with SLSQP using
exact JAX Jacobians, or finite differences of the same JAX objective for comparison.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from scipy.optimize import minimize

from ._x64 import x64


@dataclass(frozen=True)
class ThrowTask:
    r: float = 0.1
    rho: float = 0.06
    ell: float = 0.3
    mu: float = 0.8
    theta0: float = 0.0
    phi0: float = np.pi / 2
    T1: float = 0.4
    T: float = 1.2
    n_knots: int = 6
    n_steps: int = 120
    a_max: float = 20.0


def spline(task: ThrowTask, a: jax.Array, t: jax.Array):
    """θ, θ̇, θ̈ at times t for knot accelerations a (piecewise-linear θ̈, exact integration)."""
    h = task.T1 / (task.n_knots - 1)
    k = jnp.clip(jnp.floor(t / h).astype(int), 0, task.n_knots - 2)
    # per-interval start values by exact integration of the linear pieces
    da = (a[1:] - a[:-1]) / h
    v_end = h * a[:-1] + 0.5 * h**2 * da
    p_end = 0.5 * h**2 * a[:-1] + h**3 * da / 6
    v0 = jnp.concatenate([jnp.zeros(1), jnp.cumsum(v_end)])
    p0 = jnp.concatenate([jnp.zeros(1), jnp.cumsum(p_end + h * v0[:-1])])
    tau = t - k * h
    acc = a[k] + da[k] * tau
    vel = v0[k] + a[k] * tau + 0.5 * da[k] * tau**2
    pos = task.theta0 + p0[k] + v0[k] * tau + 0.5 * a[k] * tau**2 + da[k] * tau**3 / 6
    return pos, vel, acc


def _pivot(task: ThrowTask, a, t, y):
    th, thd, thdd = spline(task, a, t)
    tv, nv = jnp.stack([jnp.cos(th), jnp.sin(th)]), jnp.stack([-jnp.sin(th), jnp.cos(th)])
    pdd = task.ell * (thdd * nv - thd**2 * tv)
    e = jnp.stack([jnp.cos(y[0]), jnp.sin(y[0])])
    phidd = -task.r * (e[0] * pdd[1] - e[1] * pdd[0]) / (task.rho**2 + task.r**2)
    return jnp.stack([y[1], phidd]), (th, thd, thdd, pdd, e, tv, nv)


def simulate(task: ThrowTask, a: jax.Array):
    """RK4 over the rolling phase; returns (final rod configuration at T, contact forces (f_n, f_t), θ̈, φ−θ)."""
    dt = task.T1 / task.n_steps

    def step(y, i):
        t = i * dt
        f = lambda tt, yy: _pivot(task, a, tt, yy)[0]  # noqa: E731
        k1 = f(t, y)
        k2 = f(t + dt / 2, y + dt / 2 * k1)
        k3 = f(t + dt / 2, y + dt / 2 * k2)
        k4 = f(t + dt, y + dt * k3)
        y1 = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        # contact force at the step start
        d, (th, thd, thdd, pdd, e, tv, nv) = _pivot(task, a, t, y)
        eperp = jnp.stack([-e[1], e[0]])
        cdd = pdd + task.r * (d[1] * eperp - y[1] ** 2 * e)
        return y1, jnp.stack([cdd @ nv, cdd @ tv, thdd, y[0] - th])

    yT1, rec = jax.lax.scan(step, jnp.array([task.phi0, 0.0]), jnp.arange(task.n_steps))
    th, thd, _ = spline(task, a, jnp.asarray(task.T1))
    tv, nv = jnp.stack([jnp.cos(th), jnp.sin(th)]), jnp.stack([-jnp.sin(th), jnp.cos(th)])
    e = jnp.stack([jnp.cos(yT1[0]), jnp.sin(yT1[0])])
    c = task.ell * tv + task.r * e
    cd = task.ell * thd * nv + task.r * yT1[1] * jnp.stack([-e[1], e[0]])
    dT = task.T - task.T1
    final = jnp.concatenate([c + dT * cd, jnp.array([yT1[0] + dT * yT1[1]])])
    return final, rec


def constraints(task: ThrowTask, a, goal):
    """(equalities: final − goal (3), inequalities ≥ 0: friction cone, actuator, non-penetration)."""
    final, rec = simulate(task, a)
    fn, ft, thdd, rel = rec.T
    ineq = jnp.concatenate([fn, task.mu * fn - ft, task.mu * fn + ft, task.a_max - jnp.abs(thdd),
                            rel - 0.05, np.pi - 0.05 - rel])
    return final - goal, ineq


@x64
def optimise(task: ThrowTask, goal: np.ndarray, a0: np.ndarray, exact: bool = True, maxiter: int = 200) -> dict:
    """SLSQP: minimise ∫θ̈² subject to reaching ``goal``; exact JAX Jacobians or finite differences."""
    goal = jnp.asarray(goal)
    w = task.T1 / (task.n_knots - 1)
    obj = jax.jit(lambda a: w * jnp.sum(a**2) / 100.0)
    eq = jax.jit(lambda a: constraints(task, a, goal)[0])
    ineq = jax.jit(lambda a: constraints(task, a, goal)[1])
    np_ = lambda f: (lambda x: np.asarray(f(jnp.asarray(x))))  # noqa: E731
    cons = [{"type": "eq", "fun": np_(eq)}, {"type": "ineq", "fun": np_(ineq)}]
    kw = {}
    if exact:
        cons[0]["jac"], cons[1]["jac"] = np_(jax.jit(jax.jacfwd(eq))), np_(jax.jit(jax.jacfwd(ineq)))
        kw["jac"] = np_(jax.jit(jax.grad(obj)))
    # warm up compilation outside the timed region
    for c in cons:
        c["fun"](a0)
        if "jac" in c:
            c["jac"](a0)
    hist: list[np.ndarray] = [np.asarray(a0, float)]
    t0 = time.perf_counter()
    res = minimize(np_(obj), np.asarray(a0, float), method="SLSQP", constraints=cons,
                   options={"maxiter": maxiter, "ftol": 1e-10}, callback=lambda xk: hist.append(np.array(xk)), **kw)
    wall = time.perf_counter() - t0
    # per-iterate objective, goal error |eq| and worst inequality violation (evaluated after timing)
    history = {"objective": [float(obj(jnp.asarray(x))) for x in hist],
               "goal_error": [float(np.linalg.norm(cons[0]["fun"](x))) for x in hist],
               "max_violation": [float(max(0.0, -np.min(cons[1]["fun"](x)))) for x in hist]}
    err = float(np.linalg.norm(cons[0]["fun"](res.x)))
    viol = float(max(0.0, -np.min(cons[1]["fun"](res.x))))
    return {"x": res.x, "success": bool(res.success and err < 1e-6 and viol < 1e-6), "nit": int(res.nit),
            "nfev": int(res.nfev), "time_s": wall, "goal_error": err, "max_violation": viol,
            "method": "jax-exact" if exact else "finite-difference", "history": history}


@x64
def reference_goal(task: ThrowTask, a_ref: np.ndarray) -> np.ndarray:
    """The rod configuration reached by a reference spline (a feasible goal by construction)."""
    return np.asarray(jax.jit(lambda a: simulate(task, a)[0])(jnp.asarray(a_ref, jnp.float64)))
