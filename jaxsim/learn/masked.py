"""PPO over a categorical distribution masked by the allowed set A(q) (the convention of masked PPO).

An event environment's action is a score vector over its n_c action events and, with ``idle``, one more entry for
"fire nothing"; its observation ends with the n_c-entry mask of A(q) (plant-enabled, or plant ∧ Ψ under
:class:`jaxsim.shield.SupervisorWrapper`). The policy here reads that mask from the raw observation (before
Brax's observation normaliser), puts logit −∞ (−10⁹) on every disallowed event — the idle action stays
allowed — and samples one action as a one-hot vector: the environment fires exactly the sampled event
(:func:`jaxsim.scenarios.base.select_event` takes the argmax of the scores among A(q)). ``log_prob`` and
``entropy`` are those of the masked distribution, so PPO's ratio and entropy bonus never see a forbidden action.

    ppo.train(environment=SupervisorWrapper(env, env.tables), network_factory=functools.partial(
        masked_ppo_networks, mask_size=env.num_action_events, idle=env.idle), ...)
"""
from __future__ import annotations

from collections.abc import Sequence

import jax
import jax.numpy as jnp
from brax.training import distribution, networks, types
from brax.training.agents.ppo.networks import PPONetworks
from flax import linen

NEG = -1e9
"""The logit of a disallowed action."""


class _Categorical:
    """A categorical distribution over one-hot events, from (already masked) logits."""

    def __init__(self, logits: jax.Array):
        self.logits = logits
        self.log_p = jax.nn.log_softmax(logits, axis=-1)
        p = jnp.exp(self.log_p)
        # Brax's PPO loss reports loc/scale statistics of the action distribution: here the probabilities and
        # the standard deviation of each one-hot component, √(p(1 − p))
        self.loc, self.scale = p, jnp.sqrt(p * (1.0 - p))

    def sample(self, seed: jax.Array) -> jax.Array:
        return jax.nn.one_hot(jax.random.categorical(seed, self.logits), self.logits.shape[-1])

    def mode(self) -> jax.Array:
        return jax.nn.one_hot(jnp.argmax(self.logits, axis=-1), self.logits.shape[-1])

    def log_prob(self, x: jax.Array) -> jax.Array:
        return x * self.log_p                          # summed over the event axis by the caller (event_ndims 1)

    def entropy(self) -> jax.Array:
        return -jnp.exp(self.log_p) * self.log_p

    def kl_divergence(self, old: _Categorical) -> jax.Array:
        return jnp.sum(jnp.exp(self.log_p) * (self.log_p - old.log_p), axis=-1)


class MaskedCategorical(distribution.ParametricDistribution):
    """Brax's parametric-distribution interface for :class:`_Categorical` (identity postprocessing)."""

    def __init__(self, size: int):
        super().__init__(param_size=size, postprocessor=distribution.IdentityPostprocessor(), event_ndims=1,
                         reparametrizable=False)

    def create_dist(self, parameters: jax.Array) -> _Categorical:
        return _Categorical(parameters)


def masked_logits(logits: jax.Array, obs: jax.Array, mask_size: int, idle: bool) -> jax.Array:
    """``logits`` with −10⁹ where the observation's trailing mask (``mask_size`` entries) is 0; the idle entry
    (last, with ``idle``) is always allowed."""
    mask = obs[..., obs.shape[-1] - mask_size:] > 0.5
    if idle:
        mask = jnp.concatenate([mask, jnp.ones(mask.shape[:-1] + (1,), bool)], axis=-1)
    return jnp.where(mask, logits, NEG)


def masked_ppo_networks(observation_size: int | tuple[int, ...], action_size: int, mask_size: int, idle: bool = True,
                        preprocess_observations_fn: types.PreprocessObservationFn = types
                        .identity_observation_preprocessor,
                        policy_hidden_layer_sizes: Sequence[int] = (64, 64),
                        value_hidden_layer_sizes: Sequence[int] = (64, 64),
                        activation: networks.ActivationFn = linen.swish) -> PPONetworks:
    """Brax PPO networks whose policy is :class:`MaskedCategorical` over ``action_size`` = ``mask_size`` (+1 with
    ``idle``) actions, masked by the observation's trailing ``mask_size`` entries (module docstring)."""
    if action_size != mask_size + int(idle):
        raise ValueError(f"action_size {action_size} is not the mask's {mask_size} events"
                         f"{' and the idle action' if idle else ''}")
    size = observation_size if isinstance(observation_size, int) else int(observation_size[-1])
    dist = MaskedCategorical(action_size)
    mlp = networks.MLP(layer_sizes=list(policy_hidden_layer_sizes) + [action_size], activation=activation,
                       kernel_init=jax.nn.initializers.lecun_uniform())

    def apply(processor_params, policy_params, obs):
        logits = mlp.apply(policy_params, preprocess_observations_fn(obs, processor_params))
        return masked_logits(logits, obs, mask_size, idle)

    policy = networks.FeedForwardNetwork(init=lambda key: mlp.init(key, jnp.zeros((1, size))),
                                         apply=apply)
    value = networks.make_value_network(size, preprocess_observations_fn=preprocess_observations_fn,
                                        hidden_layer_sizes=value_hidden_layer_sizes, activation=activation)
    return PPONetworks(policy_network=policy, value_network=value, parametric_action_distribution=dist)
