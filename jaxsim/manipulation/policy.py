"""The scripted, goal-directed policy of the fingers task, the same function supervised and unsupervised.

Per step, from the DES state q and the loop's allowed set A(q) (the wrapper's, :meth:`SupervisorWrapper.closed_loop`):

1. the first *wanted* event by priority that the loop allows — adjust a slipping grasp, realign, relocate a
   finger at its limit (one at a time: only while all hold), approach 1–N, rotate (while held: each rotate
   advances the lift and turn one step), retract after the goal;
2. if the loop forbids every wanted event the plant enables (the supervisor holds it back), it follows the
   supervisor: among the allowed commands, one on a shortest closed-loop path to a state where the first such
   event is allowed (:mod:`jaxsim.des.paths`); if no command shortens that path it waits for the physics;
3. with probability ε per step the random part instead issues, at rate ``rate``, a uniformly random allowed
   command (the exploration an unsupervised loop lets violate the specification).

Unsupervised, every plant-enabled event is allowed, so step 2 never applies. The action is the score vector
the environment expects (one score per action event, then the idle score): the chosen event scores 1, the idle
score is 0.5, so the wrapper fires exactly the chosen event, or none.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import State

from jaxsim import des
from jaxsim.des import paths
from jaxsim.manipulation import control


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class ScriptedPolicy:
    """``commandable[e]``: e is controllable and has a physics command; ``want``/``want_comp``: event e is wanted
    where ``want[e, j, q[want_comp[e, j]]]`` for every condition j (three for the fingers; the fixture has more);
    ``priority[e]`` (lower first); ``commands``: the commandable events in order (the environment's action
    events); ``guide``: the supervisor's closed-loop distances (None: no guide, the closed loop too large to
    list). ``epsilon``, ``rate``: exploration (static)."""

    commandable: jax.Array
    want: jax.Array
    want_comp: jax.Array
    priority: jax.Array
    commands: jax.Array
    guide: paths.Guide | None
    epsilon: float = dataclasses.field(default=0.0, metadata={"static": True})
    rate: float = dataclasses.field(default=0.1, metadata={"static": True})

    def choose(self, key: jax.Array, allowed: jax.Array, plant_ok: jax.Array, tables: des.DESTables,
               q: jax.Array) -> tuple[jax.Array, jax.Array]:
        """The event to issue (−1: none) and whether it followed the supervisor's paths; ``allowed``,
        ``plant_ok``: bool[|Σ|] over the commandable events (module docstring)."""
        k1, k2, k3 = jax.random.split(key, 3)
        n = allowed.shape[0]
        k = self.want.shape[1]
        want = jnp.all(self.want[jnp.arange(n)[:, None], jnp.arange(k)[None, :], q[self.want_comp]], axis=1)
        first = lambda m: jnp.argmin(jnp.where(m, self.priority, 1 << 20))  # noqa: E731
        scripted_ok = allowed & want
        held = want & plant_ok & ~allowed
        if self.guide is None:
            d, follow = jnp.zeros(self.commands.shape, jnp.int32), jnp.array(False)
        else:
            d0, d = paths.guide_distances(self.guide, tables, q, first(held), self.commands)
            d = jnp.where(allowed[self.commands], d * (n + 1) + self.priority[self.commands], 1 << 20)
            follow = jnp.any(held) & (jnp.min(d) < d0 * (n + 1))
        goal = jnp.where(jnp.any(scripted_ok), first(scripted_ok),
                         jnp.where(follow, self.commands[jnp.argmin(d)], -1))
        logits = jnp.where(allowed, 0.0, -jnp.inf)
        rand = jnp.where(jnp.any(allowed) & (jax.random.uniform(k2) < self.rate),
                         jax.random.categorical(k1, logits), -1)
        explore = jax.random.uniform(k3) < self.epsilon
        return (jnp.where(explore, rand, goal).astype(jnp.int32), ~explore & ~jnp.any(scripted_ok) & follow)

    def __call__(self, env, key: jax.Array, state: State) -> tuple[jax.Array, dict[str, jax.Array]]:
        """The action for ``env`` (a :class:`jaxsim.shield.SupervisorWrapper` over the fingers env) in
        ``state``, and the per-step metric ``guided``."""
        q = state.info["des"].q
        plant, allowed = env.closed_loop(q)
        e, guided = self.choose(key, allowed & self.commandable, plant & self.commandable, env.tables, q)
        scores = (self.commands == e).astype(jnp.float32)
        return jnp.append(scores, 0.5), {"guided": guided.astype(jnp.float32)}


def scripted_policy(comps: des.Components, tables: des.DESTables, agents: int, cache_dir: str | None = None,
                    epsilon: float = 0.0, rate: float = 0.1, guide: bool = True) -> ScriptedPolicy:
    """Match the ``agents``-agent model's automata (location components ``GRASP``, ``TASK``, ``AGENT_i``,
    ``CONTACTS``) to the policy's conditions, by name; with ``guide`` the guide is computed from ``tables`` (the
    closed loop of the supervisor the rollouts run under; kept in ``cache_dir``, see
    :func:`jaxsim.des.paths.guide`), without it the policy has none (step 2 never applies)."""
    names = list(comps.events)
    command = np.array([control.command_id(agents, n) for n in names], np.int32)
    commandable = (command > 0) & np.asarray(comps.controllable)
    want = np.zeros((len(names), 3, comps.next.shape[1]), bool)
    want[:, 2] = True
    want_comp = np.zeros((len(names), 3), np.int32)
    ids = range(1, agents + 1)
    order = (["adjust_grasp"] + [f"{k}_{i}" for k in ("realign", "relocate") for i in reversed(ids)]
             + [f"approach_{i}" for i in ids] + ["rotate"] + [f"retract_{i}" for i in ids])
    priority = np.full(len(names), len(order), np.int32)

    def cond(e: int, j: int, comp: str, states: set[str]) -> None:
        if comp not in comps.names:
            raise ValueError(f"the fingers policy needs the automaton {comp!r} as a DES component "
                             f"(components: {', '.join(comps.names)})")
        k = comps.names.index(comp)
        want_comp[e, j] = k
        want[e, j, :len(comps.locations[k])] = [s in states for s in comps.locations[k]]

    not_done = {"Idle", "Turning"}
    for rank, n in enumerate(order):
        if n not in names:
            continue
        e = names.index(n)
        priority[e] = rank
        kind, _, i = n.rpartition("_")
        if n == "adjust_grasp":
            cond(e, 0, "GRASP", {"Slip"}), cond(e, 1, "TASK", not_done)
        elif n == "rotate":
            cond(e, 0, "GRASP", {"Held"}), cond(e, 1, "TASK", not_done)
        else:
            state = {"realign": {"Misaligned"}, "relocate": {"Limit"}, "approach": {"Free"},
                     "retract": {"Contact", "Limit"}}[kind]
            cond(e, 0, f"AGENT_{i}", state), cond(e, 1, "TASK", {"Done"} if kind == "retract" else not_done)
            if kind == "relocate":  # one relocation at a time: the others keep holding
                cond(e, 2, "CONTACTS", {str(agents)})
    return ScriptedPolicy(commandable=jnp.asarray(commandable), want=jnp.asarray(want),
                          want_comp=jnp.asarray(want_comp), priority=jnp.asarray(priority),
                          commands=jnp.asarray(np.flatnonzero(commandable), jnp.int32),
                          guide=paths.guide(tables, comps.sizes, cache_dir=cache_dir) if guide else None,
                          epsilon=float(epsilon), rate=float(rate))

