"""System (1) rollouts and Propositions 2, 4, 5 on concrete bodies."""

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim.nonprehensile.body import batched_rollout, rollout
from jaxsim.nonprehensile.pushing import (
    angular_velocity_monotone, concurrent_point, contact_wrenches, curve_boundary, plane_positively_spans,
    polygon_boundary, positively_spans, radius_critical_points, two_sided_torque_points)

rng = np.random.default_rng(5)


def test_thrust_through_com_is_uniform_acceleration_and_vmap_matches():
    F = jnp.array([[1.0, 0.0, 0.0]])
    phi0 = 0.7
    s0 = jnp.array([0.0, 0.0, phi0, 0.0, 0.0, 0.0])
    traj = rollout(s0, jnp.ones((50, 1)), F, 0.02)
    t = 1.0  # x(t) = ½ t² along the body x-axis (RK4 is exact on this polynomial motion)
    np.testing.assert_allclose(traj[-1, :2], 0.5 * t**2 * np.array([np.cos(phi0), np.sin(phi0)]), atol=1e-5)
    S0 = jnp.asarray(rng.normal(size=(4, 6)), jnp.float32)
    US = jnp.asarray(rng.uniform(-1, 1, size=(4, 30, 2)), jnp.float32)
    F2 = jnp.array([[1.0, 0.0, 0.0], [0.0, 1.0, -0.8]])
    batch = batched_rollout(S0, US, F2, 0.05)
    np.testing.assert_allclose(batch[2], rollout(S0[2], US[2], F2, 0.05), atol=1e-5)


def test_proposition2_same_sign_torques_cannot_reverse_spin():
    key = jax.random.PRNGKey(0)
    same = np.array([[0.0, 1.0, 0.5], [1.0, 0.0, 0.3]])
    opposite = np.array([[0.0, 1.0, 0.5], [1.0, 0.0, -0.3]])
    assert angular_velocity_monotone(same, key)  # φ̈ = Σ u_i τ_i ≥ 0: never controllable
    assert not angular_velocity_monotone(opposite, key)


def random_convex_polygon(n=7):
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    rad = rng.uniform(0.6, 1.4, n)
    pts = np.stack([rad * np.cos(ang), rad * np.sin(ang)], 1)
    from scipy.spatial import ConvexHull
    return pts[ConvexHull(pts).vertices]  # CCW


def test_proposition4_every_body_has_a_two_sided_torque_push_point():
    for _ in range(5):
        V = random_convex_polygon()
        com = V.mean(0) + rng.uniform(-0.1, 0.1, 2)
        b = polygon_boundary(V, com)
        for mu in (0.05, 0.5):
            idx = two_sided_torque_points(b, mu)
            assert len(idx) > 0
            # the proof's point: the perimeter point nearest the COM (dr/ds = 0, r ≠ 0) works
            nearest = np.argmin(np.linalg.norm(b.points, axis=1))
            assert nearest in idx and nearest in radius_critical_points(b)
        assert len(two_sided_torque_points(b, 0.0)) == 0
    blob = curve_boundary(lambda p: 1 + 0.3 * np.cos(3 * p), com=np.array([0.1, -0.05]))
    assert len(two_sided_torque_points(blob, 0.1)) > 0


def test_proposition5_positive_spanning_of_contact_wrenches():
    for _ in range(3):
        V = random_convex_polygon()
        b = polygon_boundary(V, V.mean(0))
        assert positively_spans(contact_wrenches(b, 0.0))  # not a circle: normals span (f_x, f_y, τ)
    disk = lambda p: np.ones_like(p)  # noqa: E731
    off = curve_boundary(disk, com=np.array([0.3, 0.0]), n=90)
    W = contact_wrenches(off, 0.0)
    C, rms = concurrent_point(off.points, off.normals)
    assert rms < 1e-9 and np.linalg.norm(C) > 0.29  # normals meet at the center, not the COM
    assert not positively_spans(W) and plane_positively_spans(W)  # Prop. 3 condition on the plane P
    centred = contact_wrenches(curve_boundary(disk, com=np.zeros(2), n=90), 0.0)
    # P is the τ = 0 plane (every line of action through the COM): excluded by Prop. 3, and no R³ spanning
    assert np.abs(centred[:, 2]).max() < 1e-12 and not positively_spans(centred)
    assert positively_spans(contact_wrenches(curve_boundary(disk, com=np.zeros(2), n=90), 0.2))
