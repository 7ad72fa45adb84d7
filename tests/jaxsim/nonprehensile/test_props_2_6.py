"""Proposition 2 (sufficiency, on concrete thruster pairs) and Proposition 6 (R_U follows R_A's paths).

Expected values, derived by hand:

* Prop. 2: with unilateral thrusters and durations t_i ≥ t_min, φ̇(T) = Σ_i τ_{k(i)} t_i.  If τ1, τ2 have the
  same sign (or one is 0) then |φ̇(T)| ≥ t_min · (k/2) · (|τ1| + |τ2|) > 0, so no maneuver ends at rest:
  the certificate must fail with at least that residual.  With τ1 > 0 > τ2 the seed claims
  controllability; the certificate (a rest-to-rest loop whose 6 × 2k endpoint Jacobian has rank 6)
  must be found.
* Prop. 6: X1' = (cos φ, sin φ, 0), X2' = (−sin φ, cos φ, τ).  Only X1' depends on φ through DX1'·X2' =
  τ(−sin φ, cos φ, 0) and DX2'·X1' = 0 (X1' has no φ component), so [X1', X2'] = τ(sin φ, −cos φ, 0) and
  det(X1', X2', [X1', X2']) = τ² (expand along the third coordinate).  Tracking a path with waypoints
  spaced h apart needs commutator loops of size ε = O(h^½), so the deviation from the path shrinks like
  h^½: a factor 2 per 4× more waypoints.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import lie_bracket
from jaxsim.nonprehensile.planner3r import Robot3R, collides, follow_path, forward, inverse, link_fields, link_segments
from jaxsim.nonprehensile.thrusters import two_thruster_certificate

OPPOSITE = [  # τ1 > 0 > τ2: controllable by Prop. 2
    [[0.0, 1.0, 0.5], [1.0, 0.0, -0.3]],
    [[1.0, 0.0, 0.7], [0.6, 0.8, -0.2]],
    [[-0.2, 1.0, 0.9], [0.3, -1.0, -0.1]],
]
NOT_OPPOSITE = [  # same signs, or a torque-free thruster: not controllable
    [[0.0, 1.0, 0.5], [1.0, 0.0, 0.3]],
    [[0.0, -1.0, -0.4], [0.8, 0.6, -0.9]],
    [[0.0, 1.0, 0.5], [1.0, 0.0, 0.0]],
]


@pytest.mark.parametrize("F", OPPOSITE)
def test_proposition2_opposite_torques_have_a_rank6_rest_loop(F):
    c = two_thruster_certificate(np.array(F))
    assert c.found and c.closure < 1e-9 and np.all(c.durations > 0)
    # rank 6, robustly: the smallest singular value dwarfs the closure error of the loop
    assert c.singular_values.shape == (6,) and c.singular_values[-1] > max(0.1, 1e6 * c.closure)


@pytest.mark.parametrize("F", NOT_OPPOSITE)
def test_proposition2_same_sign_torques_never_return_to_rest(F):
    k, t_min = 4, 0.1
    c = two_thruster_certificate(np.array(F), k=k, t_min=t_min)
    tau = np.abs(np.array(F)[:, 2])
    assert not c.found
    assert c.velocity_residual >= t_min * (k / 2) * tau.sum() * (1 - 1e-9)


def test_proposition6_kinematic_brackets_span():
    rb = Robot3R()
    X1, X2 = link_fields(rb)
    rng = np.random.default_rng(6)
    with jax.enable_x64(True):
        Q = jnp.asarray(rng.uniform(-3, 3, (16, 3)))
        B = jax.vmap(lie_bracket(X1, X2))(Q)
        phi = np.asarray(Q[:, 2])
        np.testing.assert_allclose(B, rb.tau * np.stack([np.sin(phi), -np.cos(phi), 0 * phi], 1), atol=1e-12)
        M = jnp.stack([jax.vmap(X1)(Q), jax.vmap(X2)(Q), B], 1)
        np.testing.assert_allclose(np.linalg.det(np.asarray(M)), rb.tau**2, rtol=1e-10)


def test_proposition6_passive_robot_follows_actuated_path_arbitrarily_closely():
    rb = Robot3R()
    th0, th1 = np.array([-0.5, 1.2, 0.3]), np.array([0.4, 0.9, -0.4])
    box = np.array([[0.15, 0.30], [0.25, 0.30], [0.25, 0.36], [0.15, 0.36]])
    dense_th = th0 + np.linspace(0, 1, 2001)[:, None] * (th1 - th0)
    assert not collides(link_segments(rb, dense_th), [box], 0.02).any()  # the R_A path is in M_free
    dense = np.asarray(forward(rb, dense_th), float)
    W = np.array([1.0, 1.0, rb.l3])
    devs, ends = [], []
    for N in (10, 40, 160):
        qp = np.asarray(forward(rb, th0 + np.linspace(0, 1, N + 1)[:, None] * (th1 - th0)), float)
        q = follow_path(rb, qp)
        devs.append(np.min(np.linalg.norm((q[:, None] - dense[None]) * W, axis=-1), 1).max())
        ends.append(np.abs(q[-1] - qp[-1]).max())
    ratios = np.array(devs[:-1]) / np.array(devs[1:])
    assert np.all((ratios > 1.6) & (ratios < 2.5)), devs  # h^½ convergence
    assert ends[2] < ends[1] < ends[0] and ends[2] < 1e-3
    th = inverse(rb, q, xp=np)  # finest tracking stays in M_free (joint limits, no collision)
    assert np.all(np.isfinite(th)) and np.all((np.abs(th[:, 0]) < 1.17) & (th[:, 1] > 0.5) & (th[:, 1] < 1.95))
    assert not collides(link_segments(rb, th), [box], 0.02).any()
