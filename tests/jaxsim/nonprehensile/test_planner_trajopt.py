"""3R planner (§4.1), time scaling, and the one-joint trajectory optimiser (§4.2)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.nonprehensile.one_joint import Rod, contact_force, contact_gap, contact_state, rollout
from jaxsim.nonprehensile.planner3r import (
    Robot3R, collides, forward, inverse, link_segments, plan, segment_coefficients, time_scale)
from jaxsim.nonprehensile.trajopt import ThrowTask, constraints, optimise, reference_goal, spline

rng = np.random.default_rng(3)
robot = Robot3R()


def test_inverse_kinematics_round_trip():
    th = np.stack([rng.uniform(-1.1, 1.1, 20), rng.uniform(0.6, 1.9, 20), rng.uniform(-3, 3, 20)], 1)
    np.testing.assert_allclose(inverse(robot, np.asarray(forward(robot, th), float), xp=np), th, atol=1e-5)


def test_time_scale_matches_bang_bang():
    # m = (1, 0.5), c = 0, |τ| ≤ 1: acceleration bound 1, rest-to-rest time over S is 2 √S.
    S, n = 0.5, 400
    m = np.tile([1.0, 0.5], (n, 1))
    x, T = time_scale(m, np.zeros_like(m), S / (n - 1), np.array([1.0, 1.0]))
    assert abs(T - 2 * np.sqrt(S)) < 0.01 and x[0] == 0 and x[-1] == 0


def test_planner_finds_collision_free_limited_path_and_passive_torque_vanishes():
    qi = np.asarray(forward(robot, np.array([-0.5, 1.2, 0.3])), float)
    qg = np.asarray(forward(robot, np.array([-0.2, 1.0, -0.2])), float)
    box = np.array([[-0.05, 0.50], [0.02, 0.50], [0.02, 0.56], [-0.05, 0.56]])
    res = plan(robot, qi, qg, [box], max_expansions=20000)
    assert res.success and res.switches >= 1
    th = inverse(robot, res.path, xp=np)
    assert np.all((th[:, 0] > -1.17) & (th[:, 0] < 1.17) & (th[:, 1] > 0.5) & (th[:, 1] < 1.95))
    assert not collides(link_segments(robot, th), [box], 0.02).any()
    seg = max(res.segments, key=lambda s: s.length)
    s, thp, m, c = segment_coefficients(robot, seg, 50)
    # along X1' / X2' the passive joint needs no torque for any ṡ, s̈ (center of percussion)
    assert np.abs(m[:, 2]).max() < 1e-9 and np.abs(c[:, 2]).max() < 1e-9
    assert np.abs(m[:, :2]).max() > 1e-3
    x, T = time_scale(m[:, :2], c[:, :2], float(s[1] - s[0]), np.array(robot.tau_max))
    sdd = np.gradient(x, s) / 2
    tau = m[:, :2] * sdd[:, None] + c[:, :2] * x[:, None]
    assert T > 0 and np.all(np.abs(tau[2:-2]) <= np.array(robot.tau_max) * 1.05)


def test_equation6_keeps_contact_and_matches_constraint_derivation():
    rod = Rod(r=0.3, rho=0.25)
    with jax.enable_x64(True):
        sp = contact_state(0.4, 0.8, 1.9, 0.7, -0.5, 0.2, rod)
        # independent: F̈ = ∇F·q̈ + q̇ᵀ∇²F q̇ = 0 with q̈ = (−u sin θ, u cos θ, −(r/ρ²) u cos(φ−θ), θ̈), solve for u
        F = lambda q: contact_gap(jnp.concatenate([q, jnp.zeros(4)]), rod)  # noqa: E731
        q, qd = sp[:4], sp[4:]
        g, H = jax.grad(F)(q), jax.hessian(F)(q)
        thdd = 1.3
        b = jnp.array([-jnp.sin(q[3]), jnp.cos(q[3]), -(rod.r / rod.rho**2) * jnp.cos(q[2] - q[3]), 0.0])
        u = -(g[3] * thdd + qd @ H @ qd) / (g @ b)
        np.testing.assert_allclose(contact_force(sp, thdd, rod), u, rtol=1e-10)
        traj = jax.jit(rollout, static_argnums=(2, 3))(sp, jnp.asarray(rng.uniform(0, 1, 200)), rod, 0.005)
        gaps = jax.vmap(lambda s: contact_gap(s, rod))(traj)
        assert float(jnp.abs(gaps).max()) < 1e-6


@pytest.mark.slow
def test_spline_is_consistent_and_optimiser_reaches_goal():
    task = ThrowTask()
    a = np.array([3.0, 4, 5, 6, 7, 8])
    with jax.enable_x64(True):
        t = jnp.linspace(0.01, task.T1 - 0.01, 50)
        pos, vel, acc = spline(task, jnp.asarray(a), t)
        h = 1e-6
        ahead, behind = spline(task, jnp.asarray(a), t + h)[0], spline(task, jnp.asarray(a), t - h)[0]
        np.testing.assert_allclose((ahead - behind) / (2 * h), vel, atol=1e-6)
        goal = reference_goal(task, a)
        eq, ineq = jax.jit(lambda x: constraints(task, x, jnp.asarray(goal)))(jnp.asarray(a))
        assert float(jnp.min(ineq)) > 0  # the reference is feasible, so the goal is reachable
        # exact Jacobian vs central differences of the same function
        f = jax.jit(lambda x: constraints(task, x, jnp.asarray(goal))[0])
        J = jax.jit(jax.jacfwd(f))(jnp.asarray(a))
        E = jnp.eye(6) * 1e-6
        Jfd = (jax.vmap(f)(jnp.asarray(a) + E) - jax.vmap(f)(jnp.asarray(a) - E)).T / 2e-6
        np.testing.assert_allclose(J, Jfd, rtol=1e-5, atol=1e-7)
    res = optimise(task, goal, np.full(6, 6.0), exact=True)
    assert res["success"] and res["goal_error"] < 1e-6
