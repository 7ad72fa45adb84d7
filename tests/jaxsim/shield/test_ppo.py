"""Brax PPO (``brax.training.agents.ppo``) through the shield, a few thousand env-steps on the Small Factory:
shielded, no violation in any training step; unshielded, some; every step counted (checked against PPO's count)."""
from __future__ import annotations

import functools

import pytest

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]


def _train(shielded: bool):
    from brax.envs.wrappers import training
    from brax.training.agents.ppo import networks

    from jaxsim.des.env import Env
    from jaxsim.shield import CountingWrapper, SupervisorWrapper, Tally, brax_ppo_train
    from symsup.explicit import synthesize
    from symsup.examples.textbook import small_factory

    env = Env.from_supervisor(synthesize(small_factory()), reward={"b2": 1.0}, weights={"l1": 0.1, "l2": 0.1},
                              idle_weight=1.0)
    wrapped = SupervisorWrapper(env, env.tables, shielded=shielded, violation_penalty=1.0)
    evaluated = SupervisorWrapper(env, env.tables, shielded=shielded, violation_penalty=1.0)
    tally = Tally(("violations",))

    def wrap_env_fn(e, episode_length, action_repeat, randomization_fn=None):
        w = training.wrap(e, episode_length=episode_length, action_repeat=action_repeat)
        return CountingWrapper(w, tally) if e is wrapped else w     # training steps only

    evals = []
    _, params, metrics = brax_ppo_train()(
        environment=wrapped, eval_env=evaluated, num_timesteps=4096, episode_length=64, num_envs=32, batch_size=32,
        num_minibatches=4, unroll_length=8, num_updates_per_batch=2, num_evals=2, num_eval_envs=8,
        wrap_env_fn=wrap_env_fn, seed=0, progress_fn=lambda step, m: evals.append((step, m)),
        network_factory=functools.partial(networks.make_ppo_networks, policy_hidden_layer_sizes=(16,),
                                          value_hidden_layer_sizes=(16,)))
    return tally.read(), evals


def test_ppo_shielded_never_violates_unshielded_does():
    shielded, evals = _train(True)
    assert shielded["env_steps"] >= 4096 and shielded["env_steps"] == evals[-1][0]   # every training step counted
    assert shielded["violations"] == 0
    unshielded, _ = _train(False)
    assert unshielded["violations"] > 0
