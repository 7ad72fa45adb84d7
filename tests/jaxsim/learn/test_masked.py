"""The masked categorical policy: it never samples a disallowed event, its log-probabilities and entropy are
those of the softmax over the allowed ones, and Brax PPO trains with it through the shield."""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.learn.masked import MaskedCategorical, masked_logits, masked_ppo_networks


def test_masked_logits_keep_the_idle_action():
    obs = jnp.array([[0.3, 9.0, 1.0, 0.0, 1.0]])            # features, then the mask of three events
    out = masked_logits(jnp.array([[1.0, 2.0, 3.0, 4.0]]), obs, 3, idle=True)
    assert out.tolist()[0][:1] == [1.0] and out[0, 1] < -1e8 and out[0, 2:].tolist() == [3.0, 4.0]
    assert masked_logits(jnp.zeros((1, 3)), obs, 3, idle=False)[0, 1] < -1e8


def test_samples_log_probs_and_entropy_are_the_allowed_softmax():
    dist = MaskedCategorical(4)
    logits = masked_logits(jnp.array([0.5, -1.0, 2.0, 0.0]), jnp.array([1.0, 0.0, 1.0]), 3, idle=True)
    samples = jax.vmap(lambda k: dist.sample(logits, k))(jax.random.split(jax.random.PRNGKey(0), 4000))
    counts = np.asarray(samples.sum(axis=0))
    assert counts[1] == 0 and counts.sum() == 4000 and np.all(np.asarray(samples).sum(axis=1) == 1)
    allowed = np.array([0.5, 2.0, 0.0])
    p = np.exp(allowed - allowed.max()) / np.exp(allowed - allowed.max()).sum()
    assert counts[[0, 2, 3]] / 4000 == pytest.approx(p, abs=0.03)
    for k, i in enumerate((0, 2, 3)):
        assert float(dist.log_prob(logits, jax.nn.one_hot(i, 4))) == pytest.approx(np.log(p[k]), abs=1e-5)
    assert float(dist.entropy(logits, jax.random.PRNGKey(1))) == pytest.approx(-(p * np.log(p)).sum(), abs=1e-5)
    assert np.argmax(np.asarray(dist.mode(logits))) == 2


def test_action_size_must_be_the_mask_and_idle():
    with pytest.raises(ValueError, match="action_size 5 is not the mask's 3 events and the idle action"):
        masked_ppo_networks(10, 5, mask_size=3)


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_ppo_with_the_masked_policy_fires_only_allowed_events():
    """Unshielded (the mask is plant-enabled only), the masked policy never fires an event the plant refuses:
    no model mismatch in training; shielded (plant ∧ Ψ), no violation either."""
    from brax.envs.wrappers import training

    from jaxsim.des.env import Env
    from jaxsim.shield import CountingWrapper, SupervisorWrapper, Tally, brax_ppo_train
    from symsup.explicit import synthesize
    from symsup.examples.textbook import small_factory

    env = Env.from_supervisor(synthesize(small_factory()), reward={"b2": 1.0}, weights={"l1": 0.1, "l2": 0.1},
                              idle_weight=1.0)
    for shielded in (True, False):
        wrapped = SupervisorWrapper(env, env.tables, shielded=shielded)
        tally = Tally(("violations", "mismatches"))

        def wrap_env_fn(e, episode_length, action_repeat, randomization_fn=None, wrapped=wrapped, tally=tally):
            w = training.wrap(e, episode_length=episode_length, action_repeat=action_repeat)
            return CountingWrapper(w, tally) if e is wrapped else w

        brax_ppo_train()(environment=wrapped, eval_env=SupervisorWrapper(env, env.tables, shielded=shielded),
                         num_timesteps=4096, episode_length=64, num_envs=32, batch_size=32, num_minibatches=4,
                         unroll_length=8, num_updates_per_batch=2, num_evals=2, num_eval_envs=8,
                         wrap_env_fn=wrap_env_fn, seed=0, normalize_observations=True,
                         network_factory=functools.partial(masked_ppo_networks, mask_size=env.num_action_events,
                                                           idle=env.idle, policy_hidden_layer_sizes=(16,),
                                                           value_hidden_layer_sizes=(16,)))
        total = tally.read()
        assert total["env_steps"] >= 4096 and total["mismatches"] == 0
        assert total["violations"] == 0 or not shielded
