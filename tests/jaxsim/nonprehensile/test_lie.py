"""Lie brackets, LARC and Sussmann's test; Propositions 1 and 3 at random states.

Expected values derived by hand (not by the code under test).  Write s = (q, v), c = cos φ, s_φ = sin φ.

Proposition 1, f1 = (0, 1, τ):  X1 = (0; g), g = (−s_φ, c, τ), g' = (−c, −s_φ, 0), g'' = (s_φ, −c, 0),
g''' = (c, s_φ, 0) (derivatives in φ).  With [X, Y] = DY·X − DX·Y and X0 = (v; 0):
  X2 = [X0, X1]                 = (−g; φ̇ g')
  X3 = [X1, [X0, X1]]           = (0; 2τ g')
  [X0, [X0, X1]]                = (−2φ̇ g'; φ̇² g'')
  X4 = [X1, [X0, [X0, X1]]]     = (−2τ g'; 2τ φ̇ g'')
  X5 = [X1, X4]                 = (0; 2τ² g'')
  X6 = [X0, X5]                 = (−2τ² g''; 2τ² φ̇ g''')
Reordering columns to (X1, X3, X5 | X2, X4, X6) (an odd permutation, 3 inversions) gives [[0, A], [B, C]]
with B = [g, 2τ g', 2τ² g''], A = −B, det B = 4τ³ det[g, g', g''] = 4τ⁴, so
det = −(−det[[0, A], [B, C]]) ... = −(−det A · det B) = −det(B)² = −16 τ⁸   (the seed's value holds).

Proposition 3, f1 = (1, 0, 0), f2 = (0, 1, τ): X1 = (0; h), h = (c, s_φ, 0), X2 = (0; g):
  X3 = [X0, X1] = (−h; φ̇ h'),  X4 = [X0, X2] = (−g; φ̇ g'),  X5 = [X1, [X0, X2]] = (0; τ h'),
  X6 = [X0, X5] = (−τ h'; τ φ̇ h''),  h' = (−s_φ, c, 0), h'' = (−c, −s_φ, 0).
Columns (X1, X2, X5 | X3, X4, X6) (even permutation) give det = det(B)², B = [h, g, τ h'], det B = −τ²,
so det = τ⁴ (the seed's value holds);  [X1, [X0, X1]] = 0,  [X2, [X0, X2]] = (0; 2τ g') =
(0, 0, 0, −2τ cos φ, −2τ sin φ, 0)  (both as printed).
"""

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim import larc_rank, lie_bracket
from jaxsim.nonprehensile.body import control_field, drift
from jaxsim.nonprehensile.lie import bracket_words, is_bad, sussmann_stlc, word_degree

rng = np.random.default_rng(8)


def random_states(n, zero_velocity=False):
    s = rng.normal(size=(n, 6))
    s[:, 2] = rng.uniform(-np.pi, np.pi, n)
    if zero_velocity:
        s[:, 3:] = 0
    return s


def test_bracket_of_linear_fields():
    # X = A s, Y = B s  ⇒  [X, Y](s) = B A s − A B s.
    A, B = rng.normal(size=(2, 4, 4))
    s = rng.normal(size=4)
    with jax.enable_x64(True):
        Z = lie_bracket(lambda x: jnp.asarray(A) @ x, lambda x: jnp.asarray(B) @ x)
        np.testing.assert_allclose(Z(jnp.asarray(s)), (B @ A - A @ B) @ s, rtol=1e-10, atol=1e-12)


def test_bracket_is_antisymmetric_and_jacobi():
    X = lambda s: jnp.stack([jnp.sin(s[1]), s[0] * s[2], jnp.cos(s[0])])  # noqa: E731
    Y = lambda s: jnp.stack([s[2] ** 2, jnp.exp(0.1 * s[0]), s[1]])  # noqa: E731
    Z = lambda s: jnp.stack([s[1], -s[0], s[0] * s[1]])  # noqa: E731
    with jax.enable_x64(True):
        s = jnp.asarray(rng.normal(size=3))
        np.testing.assert_allclose(lie_bracket(X, Y)(s), -lie_bracket(Y, X)(s), atol=1e-12)
        jac = (lie_bracket(X, lie_bracket(Y, Z))(s) + lie_bracket(Y, lie_bracket(Z, X))(s)
               + lie_bracket(Z, lie_bracket(X, Y))(s))
        np.testing.assert_allclose(jac, 0.0, atol=1e-10)


def _prop1_fields(tau):
    X0, X1 = drift, control_field(jnp.stack([0.0 * tau, 1.0 + 0.0 * tau, tau]))
    X2 = lie_bracket(X0, X1)
    X3 = lie_bracket(X1, X2)
    X4 = lie_bracket(X1, lie_bracket(X0, X2))
    X5 = lie_bracket(X1, X4)
    X6 = lie_bracket(X0, X5)
    return [X1, X2, X3, X4, X5, X6]


def _prop3_fields(tau):
    X0 = drift
    X1 = control_field(jnp.stack([1.0 + 0.0 * tau, 0.0 * tau, 0.0 * tau]))
    X2 = control_field(jnp.stack([0.0 * tau, 1.0 + 0.0 * tau, tau]))
    X3, X4 = lie_bracket(X0, X1), lie_bracket(X0, X2)
    X5 = lie_bracket(X1, X4)
    X6 = lie_bracket(X0, X5)
    return [X1, X2, X3, X4, X5, X6, lie_bracket(X1, X3), lie_bracket(X2, X4)]


def _evaluate(make_fields, S, taus):
    """Fields built from a traced τ, evaluated for a batch of (state, τ) pairs in one compilation."""
    with jax.enable_x64(True):
        fn = jax.jit(jax.vmap(lambda s, t: jnp.stack([X(s) for X in make_fields(t)])))
        return np.asarray(fn(jnp.asarray(S), jnp.asarray(taus)))


def test_proposition1_determinant_and_brackets():
    S = random_states(24)
    tau = rng.uniform(-2.5, 2.5, 24)
    tau[:2] = [0.0, 1e-3]
    vals = _evaluate(_prop1_fields, S, tau)  # (B, 6 fields, 6)
    dets = np.linalg.det(np.transpose(vals, (0, 2, 1)))
    np.testing.assert_allclose(dets, -16 * tau**8, rtol=1e-9, atol=1e-30)
    phi, phid, t = S[:, 2], S[:, 5][:, None], tau[:, None]
    c, s = np.cos(phi), np.sin(phi)
    z = np.zeros_like(c)
    g = np.stack([-s, c, tau], 1)
    g1, g2, g3 = np.stack([-c, -s, z], 1), np.stack([s, -c, z], 1), np.stack([c, s, z], 1)
    Z3 = np.zeros_like(g)
    expected = [
        np.hstack([Z3, g]),
        np.hstack([-g, phid * g1]),
        np.hstack([Z3, 2 * t * g1]),
        np.hstack([-2 * t * g1, 2 * t * phid * g2]),
        np.hstack([Z3, 2 * t**2 * g2]),
        np.hstack([-2 * t**2 * g2, 2 * t**2 * phid * g3]),
    ]
    for k, e in enumerate(expected):
        np.testing.assert_allclose(vals[:, k], e, atol=1e-10)


def test_larc_rank_detects_torque_free_pair():
    S = random_states(3)
    assert np.all(larc_rank(_prop3_fields(np.float64(0.0))[:6], S) == 4)
    assert np.all(larc_rank(_prop3_fields(np.float64(0.5))[:6], S) == 6)


def test_proposition3_determinant_and_bad_brackets():
    S = random_states(24)
    tau = rng.uniform(-2.5, 2.5, 24)
    vals = _evaluate(_prop3_fields, S, tau)
    dets = np.linalg.det(np.transpose(vals[:, :6], (0, 2, 1)))
    np.testing.assert_allclose(dets, tau**4, rtol=1e-9)
    phi, t = S[:, 2], tau
    np.testing.assert_allclose(vals[:, 6], 0.0, atol=1e-12)
    exp = np.zeros((24, 6))
    exp[:, 3], exp[:, 4] = -2 * t * np.cos(phi), -2 * t * np.sin(phi)
    np.testing.assert_allclose(vals[:, 7], exp, atol=1e-10)
    exp5 = np.zeros((24, 6))
    exp5[:, 3], exp5[:, 4] = -t * np.sin(phi), t * np.cos(phi)
    np.testing.assert_allclose(vals[:, 4], exp5, atol=1e-10)


def test_hall_basis_sizes_and_badness():
    # Witt's formula: dimensions of the free Lie algebra's graded pieces on 3 letters: 3, 3, 8, 18.
    words = bracket_words(3, 4)
    assert [sum(word_degree(w) == k for w in words) for k in range(1, 5)] == [3, 3, 8, 18]
    assert is_bad(0, 3) and is_bad((1, (0, 1)), 3) and not is_bad((0, 1), 3) and not is_bad((2, (0, 1)), 3)


def test_sussmann_proposition3_stlc_only_at_zero_velocity():
    X1, X2 = control_field(np.array([1.0, 0.0, 0.0])), control_field(np.array([0.0, 1.0, 0.8]))
    rest = random_states(3, zero_velocity=True)
    moving = random_states(2)
    res = sussmann_stlc(drift, [X1, X2], np.vstack([rest, moving]), degree=4)
    assert [r.stlc for r in res] == [True, True, True, False, False]
    assert all(r.larc for r in res)
    # at a moving state the only failure is the drift itself (degree 1, nothing of lower degree)
    assert [w for w, ok in res[3].bad if not ok] == ["X0"]


def test_sussmann_rejects_single_thruster_and_torque_free_pair():
    rest = random_states(1, zero_velocity=True)[0]
    single = sussmann_stlc(drift, [control_field(np.array([0.0, 1.0, 0.7]))], rest, degree=3)
    assert not single.stlc and ("[X1,[X0,X1]]", False) in single.bad
    fields = [control_field(np.array([1.0, 0, 0])), control_field(np.array([0, 1.0, 0]))]
    no_torque = sussmann_stlc(drift, fields, rest, 3)
    assert not no_torque.larc and no_torque.rank == 4
