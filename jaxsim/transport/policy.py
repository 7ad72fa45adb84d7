"""The transport's scripted policy: the fingers' and the fixture's per-step rule (the first wanted event the loop
allows, else a step along the supervisor's closed-loop paths, with ε-exploration; see
:class:`jaxsim.manipulation.policy.ScriptedPolicy`) over *rules*, several of which may want the same event.
In priority order:

1. ``stop`` at the goal while the team pushes;
2. ``undock_i`` of a halted robot while NEAR_STOP is Halted (after a near-collision's stop: back off along the
   route to the safe stop);
3. ``undock_i`` of a docked or docking robot at the goal, the team still;
4. ``push`` with every robot docked, the team still, away from the goal, no near-collision or slip pending;
5. ``dock_i`` of an idle, returning or halted robot away from the goal with no near-collision pending, in two waves: of
   each pair (2m − 1, 2m), whose routes may cross, first the robot whose slot is nearer the object's middle,
   then its partner once it is docked (:func:`first_wave`). Routes of different pairs never cross.

A near-collision's ``stop`` is *urgent*: where NEAR_STOP is in Alarm and the loop allows stop, the policy
stops whatever the exploration drew (the supervisor can only disable events, not force them; a stop that
exploration delayed could come too late).

Every rule holds only where the plant enables its event, and none violates a specification, so the scripted
part alone is legal; the exploration (ε, ``rate``) is what an unsupervised loop lets violate them.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import State

from jaxsim import des
from jaxsim.des import paths
from jaxsim.transport import sim as tsim
from jaxsim.transport.model import Params

Rule = tuple[str, list[tuple[str, set[str]]]]


def rules(p: Params) -> list[Rule]:
    """(event, conditions) in priority order; a condition is (component, the states it may be in)."""
    ids = range(1, p.robots + 1)
    away, at_goal = ("GOAL", {"Away"}), ("GOAL", {"AtGoal"})
    still, clear = ("TEAM", {"Still"}), ("NEAR_STOP", {"Clear"})
    free = {"Idle", "Returning", "Halted"}
    out: list[Rule] = [("stop", [at_goal, ("TEAM", {"Pushing"})])]
    out += [(f"undock_{i}", [("NEAR_STOP", {"Halted"}), (f"ROBOT_{i}", {"Halted"})]) for i in ids]
    out += [(f"undock_{i}", [at_goal, still, (f"ROBOT_{i}", {"Docked", "Docking"})]) for i in ids]
    out.append(("push", [(f"ROBOT_{i}", {"Docked"}) for i in ids] + [still, away, clear, ("SLIP_STOP", {"Ok"})]))
    for i in ids:
        after = [] if first_wave(p, i) else [(f"ROBOT_{partner(p, i)}", {"Docked"})]
        out.append((f"dock_{i}", [(f"ROBOT_{i}", free), away, clear] + after))
    return out


def partner(p: Params, i: int) -> int:
    """The robot whose route may cross robot i's (1-based; the pairs (2m − 1, 2m)), i itself for the odd N's
    last robot."""
    j = i + 1 if i % 2 == 1 else i - 1
    return j if j <= p.robots else i


def first_wave(p: Params, i: int) -> bool:
    """Robot i docks in the first wave: it is the one of its pair whose slot is nearer the object's middle (the
    lower-numbered on a tie), or it has no partner."""
    j = partner(p, i)
    far = lambda n: abs(p.lanes[n - 1])  # noqa: E731
    return j == i or (far(i), i) < (far(j), j)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class TransportPolicy:
    """Rule r wants event ``rule_event[r]`` where ``want[r, j, q[want_comp[r, j]]]`` for every condition j; rules
    rank by their index. ``commandable[e]``: e is controllable with a physics command; ``commands``: those events
    in order (the environment's action events); ``guide``: the supervisor's closed-loop distances (None: no
    guide); ``stop``: stop's event index, urgent where ``urgent[q[urgent_comp]]``. ``epsilon``, ``rate``:
    exploration (static)."""

    commandable: jax.Array
    want: jax.Array
    want_comp: jax.Array
    rule_event: jax.Array
    commands: jax.Array
    guide: paths.Guide | None
    stop: jax.Array
    urgent_comp: jax.Array
    urgent: jax.Array
    epsilon: float = dataclasses.field(default=0.0, metadata={"static": True})
    rate: float = dataclasses.field(default=0.1, metadata={"static": True})

    def choose(self, key: jax.Array, allowed: jax.Array, plant_ok: jax.Array, tables: des.DESTables,
               q: jax.Array) -> tuple[jax.Array, jax.Array]:
        """The event to issue (−1: none) and whether it followed the supervisor's paths; ``allowed``,
        ``plant_ok``: bool[|Σ|] over the commandable events (module docstring)."""
        k1, k2, k3 = jax.random.split(key, 3)
        n, r = allowed.shape[0], self.rule_event.shape[0]
        k = self.want.shape[1]
        wanted = jnp.all(self.want[jnp.arange(r)[:, None], jnp.arange(k)[None, :], q[self.want_comp]], axis=1)
        rank = jnp.arange(r)
        first = lambda m: self.rule_event[jnp.argmin(jnp.where(m, rank, 1 << 20))]  # noqa: E731
        scripted_ok = wanted & allowed[self.rule_event]
        held = wanted & plant_ok[self.rule_event] & ~allowed[self.rule_event]
        priority = jnp.full(n, r, jnp.int32).at[self.rule_event].min(jnp.where(wanted, rank, r))
        if self.guide is None:
            d, follow = jnp.zeros(self.commands.shape, jnp.int32), jnp.array(False)
        else:
            d0, d = paths.guide_distances(self.guide, tables, q, first(held), self.commands)
            d = jnp.where(allowed[self.commands], d * (n + 1) + priority[self.commands], 1 << 20)
            follow = jnp.any(held) & (jnp.min(d) < d0 * (n + 1))
        goal = jnp.where(jnp.any(scripted_ok), first(scripted_ok),
                         jnp.where(follow, self.commands[jnp.argmin(d)], -1))
        logits = jnp.where(allowed, 0.0, -jnp.inf)
        rand = jnp.where(jnp.any(allowed) & (jax.random.uniform(k2) < self.rate),
                         jax.random.categorical(k1, logits), -1)
        explore = jax.random.uniform(k3) < self.epsilon
        urgent = self.urgent[q[self.urgent_comp]] & allowed[self.stop]
        e = jnp.where(urgent, self.stop, jnp.where(explore, rand, goal))
        return e.astype(jnp.int32), ~urgent & ~explore & ~jnp.any(scripted_ok) & follow

    def __call__(self, env, key: jax.Array, state: State) -> tuple[jax.Array, dict[str, jax.Array]]:
        """The action for ``env`` (a :class:`jaxsim.shield.SupervisorWrapper` over the transport env) in
        ``state``, and the per-step metric ``guided``."""
        q = state.info["des"].q
        plant, allowed = env.closed_loop(q)
        e, guided = self.choose(key, allowed & self.commandable, plant & self.commandable, env.tables, q)
        scores = (self.commands == e).astype(jnp.float32)
        return jnp.append(scores, 0.5), {"guided": guided.astype(jnp.float32)}


def transport_policy(comps: des.Components, tables: des.DESTables, p: Params, cache_dir: str | None = None,
                     epsilon: float = 0.0, rate: float = 0.1, guide: bool = True) -> TransportPolicy:
    """The scripted policy over the model's components (matched by name); with ``guide`` its closed-loop guide
    from ``tables`` (kept in ``cache_dir``, :func:`jaxsim.des.paths.guide`)."""
    names = list(comps.events)
    command = np.array([tsim.command_id(p, n) for n in names], np.int32)
    commandable = (command > 0) & np.asarray(comps.controllable)
    order = rules(p)
    width = max(len(c) for _, c in order)
    want = np.ones((len(order), width, comps.next.shape[1]), bool)
    want_comp = np.zeros((len(order), width), np.int32)

    def component(name: str) -> int:
        if name not in comps.names:
            raise ValueError(f"the transport policy needs the automaton {name!r} as a DES component")
        return comps.names.index(name)

    for r, (event, conds) in enumerate(order):
        if event not in names:
            raise ValueError(f"the transport policy needs the event {event!r} in the model")
        for j, (comp, states) in enumerate(conds):
            c = component(comp)
            want_comp[r, j] = c
            want[r, j, :len(comps.locations[c])] = [s in states for s in comps.locations[c]]
    near = component("NEAR_STOP")
    urgent = np.zeros(comps.next.shape[1], bool)
    urgent[:len(comps.locations[near])] = [s == "Alarm" for s in comps.locations[near]]
    return TransportPolicy(commandable=jnp.asarray(commandable), want=jnp.asarray(want),
                           want_comp=jnp.asarray(want_comp),
                           rule_event=jnp.asarray([names.index(e) for e, _ in order], jnp.int32),
                           commands=jnp.asarray(np.flatnonzero(commandable), jnp.int32),
                           guide=paths.guide(tables, comps.sizes, cache_dir=cache_dir) if guide else None,
                           stop=jnp.int32(names.index("stop")), urgent_comp=jnp.int32(near),
                           urgent=jnp.asarray(urgent), epsilon=float(epsilon), rate=float(rate))
