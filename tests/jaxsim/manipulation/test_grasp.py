"""Force closure: hand-placed grasps with known answers, and the jittable test against the LP reference."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.manipulation.grasp import force_closure, force_closure_lp, grasp_rank

A, S = 0.1, 0.05
C = np.zeros(2)
_jfc = jax.jit(force_closure)


def _fc(pos, normal, mu, active=None):
    pos, normal = np.asarray(pos, float), np.asarray(normal, float)
    active = np.ones(len(pos)) if active is None else np.asarray(active, float)
    jx = bool(_jfc(jnp.asarray(pos), jnp.asarray(normal), jnp.asarray(active), jnp.asarray(C), mu, A))
    return jx, force_closure_lp(pos, normal, active, C, mu, A), grasp_rank(pos, normal, active, C, mu, A)


CASES = [  # (name, positions, inward normals, mu, closed, rank)
    ("antipodal pair with friction", [[A, 0], [-A, 0]], [[-1, 0], [1, 0]], 0.5, True, 3),
    ("four face centres, frictionless", [[A, 0], [-A, 0], [0, A], [0, -A]],
     [[-1, 0], [1, 0], [0, -1], [0, 1]], 0.0, False, 2),
    ("four offset, frictionless", [[A, S], [-A, -S], [S, A], [-S, -A]], [[-1, 0], [1, 0], [0, -1], [0, 1]],
     0.0, True, 3),
    ("two on one face: rank 3, not closed", [[A, S], [A, -S]], [[-1, 0], [-1, 0]], 0.5, False, 3),
    ("three faces, mixed offsets: rank 3, not closed", [[S, A], [-A, -S], [-S, -A]], [[0, -1], [1, 0], [0, 1]],
     0.5, False, 3),
    ("single contact", [[A, 0]], [[-1, 0]], 0.8, False, 2),
]


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name,pos,normal,mu,closed,rank", CASES, ids=[c[0] for c in CASES])
def test_known_grasps(name, pos, normal, mu, closed, rank):
    jx, lp, r = _fc(pos, normal, mu)
    assert (jx, lp, r) == (closed, closed, rank)


@pytest.mark.timeout(60)
def test_inactive_contacts_are_ignored():
    pos = [[A, 0], [-A, 0], [0, A]]
    normal = [[-1, 0], [1, 0], [0, -1]]
    assert _fc(pos, normal, 0.5, [1, 1, 0])[:2] == (True, True)
    assert _fc(pos, normal, 0.5, [1, 0, 1])[:2] == (False, False)


@pytest.mark.timeout(120)
def test_agrees_with_lp_on_random_grasps():
    rng = np.random.default_rng(0)
    closed = 0
    for _ in range(200):
        side = rng.integers(0, 4, 4)
        ang = side * np.pi / 2
        n = np.stack([np.cos(ang), np.sin(ang)], 1)
        t = np.stack([-n[:, 1], n[:, 0]], 1)
        pos = A * n + rng.uniform(-A, A, 4)[:, None] * t
        jx, lp, _ = _fc(pos, -n, rng.uniform(0, 0.8), rng.random(4) < 0.8)
        assert jx == lp
        closed += lp
    assert 20 < closed < 180  # both outcomes exercised
