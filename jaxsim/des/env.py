"""A Brax environment over any compiled supervisor, without physics: scheduling problems as vectorised RL tasks.

The DES is G ‖ E with states q = (q_0, …, q_{C−1}), events Σ = Σc ∪ Σu (:mod:`jaxsim.des.runtime`). One env-step
from q with action event e (σ_e ∈ Σc, or −1: none):

1. q' = δ(σ_e, q) (nothing if e = −1; a plant-disabled e is a model mismatch and changes nothing);
2. the plant produces at most one uncontrollable event: u ∈ U(q') = {σ ∈ Σu : δ_G(σ, q') defined} with
   P(u = σ) = w_σ / (w_∅ + Σ_{σ' ∈ U(q')} w_σ'), and no event with probability w_∅ / (…) (``idle_weight``);
   q'' = δ(u, q');
3. reward r = R(q, e, q') + R(q', u, q''), R a user function of (state, event, next state), e.g.
   :func:`event_reward` (products finished in a Small Factory: R = [σ = b2]).

``state.pipeline_state`` is a :class:`Clock` (env-steps since reset: 0 marks an episode start, see
:func:`jaxsim.scenarios.base.is_fresh`); ``state.info["des"]`` the DES state. Observation: one-hot q_c per component
(Σ_c |Q_c| entries), then the n_c-entry mask of the allowed action events (plant-enabled here;
:class:`jaxsim.shield.SupervisorWrapper` writes plant ∧ Ψ). Metrics: ``violations``, ``mismatches`` (this step),
``fired`` (events applied this step). ``done`` is always 0 (truncate with Brax's ``EpisodeWrapper``).

Any supervisor works: ``Env.from_supervisor(sup, ...)`` compiles it (``.gen`` or CIF, explicit or symbolic,
:func:`jaxsim.des.compile_supervisor`); :func:`optimal_return` computes the best expected return of the closed
loop exactly, by dynamic programming over its reachable graph.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

import jax
import jax.numpy as jnp
import numpy as np
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import State

from jaxsim.des import runtime
from jaxsim.des.compile import compile_supervisor
from jaxsim.des.components import Components, des_components
from jaxsim.des.tables import DESTables
from jaxsim.scenarios.base import EventEnv, is_fresh
from symsup.supervisor import Supervisor

RewardFn = Callable[[jax.Array, jax.Array, jax.Array], jax.Array]
"""R(q, e, q') → float: reward of event e (−1: none) taking the DES from q to q'."""


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Clock:
    """The DES environment's pipeline state: env-steps since the episode began."""

    time: jax.Array


def event_reward(weights: jax.Array | np.ndarray) -> RewardFn:
    """R(q, e, q') = weights[e], 0 for e = −1 (:class:`Env` gives refused, plant-disabled events no reward)."""
    w = jnp.asarray(weights, jnp.float32)
    return lambda q, e, q2: jnp.where(e >= 0, w[jnp.maximum(e, 0)], 0.0)


class Env(EventEnv):
    """A DES as a Brax environment (module docstring). ``weights[σ]`` (float[|Σ|], read for σ ∈ Σu) and
    ``idle_weight`` (w_∅) give the distribution of the uncontrollable events; ``reward`` is R; ``action_events``
    (default: every controllable event) are the events the action scores; ``idle`` adds an idle score."""

    def __init__(self, tables: DESTables, reward: RewardFn, weights: jax.Array | np.ndarray | None = None,
                 idle_weight: float = 0.0, action_events: np.ndarray | None = None, idle: bool = True,
                 sizes: np.ndarray | None = None):
        ctrl = np.asarray(tables.controllable)
        self.tables = tables
        self.reward_fn = reward
        w = np.ones(ctrl.shape[0], np.float32) if weights is None else np.asarray(weights, np.float32)
        self.weights = jnp.asarray(np.where(ctrl, 0.0, w), jnp.float32)
        self.idle_weight = float(idle_weight)
        self.action_events = jnp.asarray(np.flatnonzero(ctrl) if action_events is None else action_events,
                                         jnp.int32)
        self.idle = bool(idle)
        nxt = np.asarray(tables.next)
        # |Q_c|: one past the largest state index any component reaches (tables are padded to a common |Q|)
        self.sizes = np.asarray(sizes if sizes is not None else
                                np.maximum(nxt.max(axis=(1, 2)), np.asarray(tables.initial)) + 1, np.int64)
        self._offsets = jnp.asarray(np.concatenate([[0], np.cumsum(self.sizes)[:-1]]), jnp.int32)

    @classmethod
    def from_supervisor(cls, sup: Supervisor, reward: Mapping[str, float] | RewardFn,
                        weights: Mapping[str, float] | None = None, idle_weight: float = 0.0, idle: bool = True,
                        **compile_options) -> Env:
        """The environment of any :class:`~symsup.supervisor.Supervisor`: ``reward`` a map event name → reward
        (:func:`event_reward`) or an R; ``weights`` event name → w_σ for σ ∈ Σu (default 1)."""
        comps = des_components(sup.model, sup)
        tables = compile_supervisor(sup, components=comps, **compile_options)
        return cls.from_components(comps, tables, reward, weights, idle_weight, idle)

    @classmethod
    def from_components(cls, comps: Components, tables: DESTables, reward: Mapping[str, float] | RewardFn,
                        weights: Mapping[str, float] | None = None, idle_weight: float = 0.0,
                        idle: bool = True) -> Env:
        names = list(comps.events)
        unknown = [n for n in list(weights or {}) + (list(reward) if isinstance(reward, Mapping) else [])
                   if n not in names]
        if unknown:
            raise ValueError(f"unknown events {unknown} (events: {', '.join(names)})")
        w = np.array([(weights or {}).get(n, 1.0) for n in names], np.float32)
        if isinstance(reward, Mapping):
            reward = event_reward(np.array([reward.get(n, 0.0) for n in names], np.float32))
        env = cls(tables, reward, w, idle_weight, idle=idle, sizes=np.asarray(comps.sizes))
        env.event_names = tuple(names)
        return env

    # -- Brax interface ------------------------------------------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return int(self.sizes.sum()) + self.num_action_events

    @property
    def backend(self) -> str:
        return "des"

    def observe(self, tables: DESTables, q: jax.Array) -> jax.Array:
        """[one-hot(q_0), …, one-hot(q_{C−1}), plant-enabled mask of the action events] as float32."""
        hot = jnp.zeros(int(self.sizes.sum()), jnp.float32).at[self._offsets + q].set(1.0)
        return jnp.concatenate([hot, self.plant_mask(tables, q).astype(jnp.float32)])

    def _metrics(self, zero=None) -> dict[str, jax.Array]:
        z = jnp.zeros(()) if zero is None else zero
        return {"violations": z, "mismatches": z, "fired": z}

    def reset(self, rng: jax.Array) -> State:
        d = runtime.init(self.tables)
        return State(pipeline_state=Clock(time=jnp.zeros((), jnp.int32)), obs=self.observe(self.tables, d.q),
                     reward=jnp.zeros(()), done=jnp.zeros(()), metrics=self._metrics(),
                     info={"des": d, "rng": rng})

    def begin(self, state: State, tables: DESTables) -> State:
        fresh = is_fresh(state.pipeline_state.time)
        d0 = runtime.init(tables)
        d = jax.tree_util.tree_map(lambda a, b: jnp.where(fresh, a, b), d0, state.info["des"])
        return state.replace(info=dict(state.info, des=d))

    def step_event(self, state: State, event: jax.Array, tables: DESTables | None = None) -> State:
        t = self.tables if tables is None else tables
        state = self.begin(state, t)
        d0 = state.info["des"]
        rng, key = jax.random.split(state.info["rng"])
        d1 = runtime.apply(t, d0, event)
        r1 = self.reward_fn(d0.q, event, d1.q) * (d1.mismatches == d0.mismatches)
        # one uncontrollable event u ~ w_σ over the plant-enabled σ ∈ Σu, none with weight w_∅
        w = jnp.where(runtime.plant_enabled(t, d1.q), self.weights, 0.0)
        logits = jnp.log(jnp.append(w, self.idle_weight))
        u = jax.random.categorical(key, logits)
        u = jnp.where((u < w.shape[0]) & (jnp.sum(w) > 0), u, runtime.NO_EVENT).astype(jnp.int32)
        d2 = runtime.apply(t, d1, u)
        reward = r1 + self.reward_fn(d1.q, u, d2.q)
        fired = ((event >= 0) & (d1.mismatches == d0.mismatches)).astype(jnp.float32) + (u >= 0)
        metrics = {"violations": (d2.violations - d0.violations).astype(jnp.float32),
                   "mismatches": (d2.mismatches - d0.mismatches).astype(jnp.float32), "fired": fired}
        return state.replace(pipeline_state=Clock(time=state.pipeline_state.time + 1), obs=self.observe(t, d2.q),
                             reward=reward.astype(jnp.float32), done=jnp.zeros(()),
                             metrics=dict(state.metrics, **metrics), info=dict(state.info, des=d2, rng=rng))


# -- the exact optimum ---------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Optimum:
    """Best expected return of the closed loop over ``horizon`` env-steps from q0 (``value``), the best
    long-run reward per env-step (``gain``, relative value iteration), and the sizes of the graph searched."""

    value: float
    gain: float
    horizon: int
    states: int
    transitions: int


def closed_loop_mdp(env: Env, tables: DESTables | None = None) -> tuple[np.ndarray, list]:
    """The MDP the shielded environment is on its reachable closed-loop graph (numpy).

    Returns (states int[N, C], actions list per state of (event or −1, [(prob, reward, next)]) ) where the
    actions are the allowed action events (plant ∧ Ψ) and, where the env has an idle score or nothing is
    allowed, −1; each outcome is one uncontrollable draw of step 2 with its reward.
    """
    t = env.tables if tables is None else tables
    nxt, plant = np.asarray(t.next), np.asarray(t.plant)
    psi_fn = jax.jit(lambda q: runtime.psi(t, q))
    reward_fn = jax.jit(env.reward_fn)
    weights = np.asarray(env.weights, np.float64)
    action_events = np.asarray(env.action_events)
    comp = np.arange(nxt.shape[0])

    def move(q, e):
        tgt = nxt[comp, q, e]
        return np.where(tgt >= 0, tgt, q)

    def plant_ok(q):
        return np.all((nxt[comp, q] >= 0) | ~plant[:, None], axis=0)

    def rew(q, e, q2):
        return float(reward_fn(jnp.asarray(q), jnp.int32(e), jnp.asarray(q2)))

    index: dict[tuple, int] = {}
    states: list[np.ndarray] = []

    def node(q):
        k = tuple(int(x) for x in q)
        if k not in index:
            index[k] = len(states)
            states.append(np.asarray(k, np.int64))
        return index[k]

    node(np.asarray(t.initial, np.int64))
    actions: list[list] = []
    i = 0
    while i < len(states):
        q = states[i]
        ok = plant_ok(q) & np.asarray(psi_fn(jnp.asarray(q, jnp.int32)))
        choices = [int(e) for e in action_events if ok[e]]
        if env.idle or not choices:
            choices.append(-1)
        acts = []
        for e in choices:
            q1 = move(q, e) if e >= 0 else q
            r1 = rew(q, e, q1)
            w = np.where(plant_ok(q1), weights, 0.0)
            total = w.sum() + env.idle_weight
            outs = []
            if total <= 0:
                outs.append((1.0, r1, node(q1)))
            else:
                if env.idle_weight > 0:
                    outs.append((env.idle_weight / total, r1 + rew(q1, -1, q1), node(q1)))
                for u in np.flatnonzero(w > 0):
                    q2 = move(q1, u)
                    outs.append((w[u] / total, r1 + rew(q1, u, q2), node(q2)))
            acts.append((e, outs))
        actions.append(acts)
        i += 1
    return np.stack(states), actions


def optimal_return(env: Env, horizon: int, tables: DESTables | None = None, gain_iterations: int = 100_000,
                   tol: float = 1e-12) -> Optimum:
    """Exhaustive search on the closed loop's graph: V_0 = 0, V_{k+1}(q) = max_a Σ_o p_o (r_o + V_k(q_o)) over
    every allowed action a (Bellman's backward induction: the best of all policies, history-dependent ones
    included) gives ``value`` = V_horizon(q0); ``gain`` = lim V_k / k, by relative value iteration (the best
    long-run reward per env-step, for an aperiodic unichain loop)."""
    states, actions = closed_loop_mdp(env, tables)
    n = len(actions)
    # flatten to arrays: per (state, action) the outcome lists
    sa_state, out_sa, out_p, out_r, out_next = [], [], [], [], []
    for s, acts in enumerate(actions):
        for _, outs in acts:
            k = len(sa_state)
            sa_state.append(s)
            for p, r, nx in outs:
                out_sa.append(k), out_p.append(p), out_r.append(r), out_next.append(nx)
    sa_state, out_sa = np.asarray(sa_state), np.asarray(out_sa)
    out_p, out_r, out_next = np.asarray(out_p), np.asarray(out_r), np.asarray(out_next)
    exp_r = np.bincount(out_sa, out_p * out_r, minlength=sa_state.shape[0])

    def backup(v):
        q = exp_r + np.bincount(out_sa, out_p * v[out_next], minlength=sa_state.shape[0])
        best = np.full(n, -np.inf)
        np.maximum.at(best, sa_state, q)
        return best

    v = np.zeros(n)
    for _ in range(horizon):
        v = backup(v)
    value = float(v[0])
    # relative value iteration on the aperiodic transform T'(h) = h/2 + T(h)/2 (gain' = gain / 2), h(q0) = 0
    h = np.zeros(n)
    g = 0.0
    for _ in range(gain_iterations):
        th = 0.5 * h + 0.5 * backup(h)
        g = float(th[0])
        nh = th - th[0]
        done = np.max(np.abs(nh - h)) < tol
        h = nh
        if done:
            break
    gain = 2.0 * g
    return Optimum(value=value, gain=gain, horizon=int(horizon), states=n, transitions=int(out_sa.shape[0]))
