"""The part feeder's scripted policy: :class:`jaxsim.manipulation.policy.ScriptedPolicy` (the fingers' per-step
rule: the first wanted event the loop allows, else a step along the supervisor's closed-loop paths, with
ε-exploration) with the feeder's wants, in priority order:

1. ``extend_1`` while the part has not reached fence 1;
2. a part misoriented at fence k < N: ``extend_{k+1}`` (to catch it), then ``sweep_k``;
3. ``retract_k`` of a fence whose part is oriented (the last fence: also misoriented, nothing is left to turn
   it).

Every want holds only where the plant enables its event and the specifications allow it, so the scripted part
alone respects them; the exploration is what an unsupervised loop lets violate them.
"""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from jaxsim import des
from jaxsim.des import paths
from jaxsim.manipulation.policy import ScriptedPolicy
from jaxsim.part_feeder import sim as fsim
from jaxsim.part_feeder.model import Params


def wants(p: Params) -> list[tuple[str, list[tuple[str, set[str]]]]]:
    """(event, conditions) in priority order; a condition is (component, the states it may be in)."""
    n = p.fences
    out = [("extend_1", [("FENCE_1", {"Retracted"}), ("PART", {"Waiting", "Up_1"})])]
    for k in range(1, n):
        mis = [(f"HOLD_{k}", {"Misoriented"}), (f"FENCE_{k}", {"Extended"})]
        out.append((f"extend_{k + 1}", mis + [(f"FENCE_{k + 1}", {"Retracted"}), ("PART", {f"At_{k}"})]))
        out.append((f"sweep_{k}", mis + [(f"FENCE_{k + 1}", {"Extended"})]))
    for k in range(1, n + 1):
        settled = {"Oriented"} | ({"Misoriented"} if k == n else set())
        out.append((f"retract_{k}", [(f"FENCE_{k}", {"Extended"}), (f"HOLD_{k}", settled)]))
    return out


def feeder_policy(comps: des.Components, tables: des.DESTables, p: Params, cache_dir: str | None = None,
                  epsilon: float = 0.0, rate: float = 0.1, guide: bool = True) -> ScriptedPolicy:
    """The scripted policy over the model's components (matched by name); with ``guide`` its closed-loop guide
    from ``tables`` (kept in ``cache_dir``, :func:`jaxsim.des.paths.guide`)."""
    names = list(comps.events)
    command = np.array([fsim.command_id(p, e) for e in names], np.int32)
    commandable = (command > 0) & np.asarray(comps.controllable)
    order = wants(p)
    width = max(len(c) for _, c in order)
    want = np.ones((len(names), width, comps.next.shape[1]), bool)
    want_comp = np.zeros((len(names), width), np.int32)
    priority = np.full(len(names), len(order), np.int32)
    for rank, (event, conds) in enumerate(order):
        if event not in names:
            raise ValueError(f"the part-feeder policy needs the event {event!r} in the model")
        e = names.index(event)
        priority[e] = rank
        for j, (comp, states) in enumerate(conds):
            if comp not in comps.names:
                raise ValueError(f"the part-feeder policy needs the automaton {comp!r} as a DES component")
            c = comps.names.index(comp)
            want_comp[e, j] = c
            want[e, j, :len(comps.locations[c])] = [s in states for s in comps.locations[c]]
    return ScriptedPolicy(commandable=jnp.asarray(commandable), want=jnp.asarray(want),
                          want_comp=jnp.asarray(want_comp), priority=jnp.asarray(priority),
                          commands=jnp.asarray(np.flatnonzero(commandable), jnp.int32),
                          guide=paths.guide(tables, comps.sizes, cache_dir=cache_dir) if guide else None,
                          epsilon=float(epsilon), rate=float(rate))

