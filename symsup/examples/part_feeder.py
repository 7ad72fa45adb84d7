"""An active part feeder (the seed's "fences along a conveyor orient arriving parts by contact"): a belt carries a
planar rectangular part past N fences, each a one-degree-of-freedom paddle with a contact sensor.

Fence k (1 … N) is hinged at the belt's side. ``extend_k`` swings it across the belt, where it stops the part and
the belt turns the part face-flush against it: *oriented* (its long axis along the belt, the target) or
*misoriented* (across), from its angle mod π. ``retract_k`` swings it back fast and lets the part pass as it is;
``sweep_k`` swings it back slowly, carrying the part most of a quarter turn round; the next fence, extended,
catches it and the belt finishes the turn there.

Plant components (Σc: commands, Σu: detections from the physics; * = marked)
  FENCE_k  Retracted* -extend_k-> Extended -retract_k-> Retracted, Extended -sweep_k-> Retracted.
  HOLD_k   Free* -contact_k-> Touch; oriented_k: Touch, Oriented, Misoriented → Oriented; misoriented_k: the same
           three → Misoriented; lost_k: the same three → Free. The part's contact with fence k and, once it has
           settled there, its orientation (a level that can rise again: the self-loops).
  PART     Waiting -arrive-> Up_1 -reach_1-> At_1 -passed_1-> Up_2 … -reach_N-> At_N -passed_N-> Gone*: where the
           part is along the belt. reach_k: it can touch fence k's line; passed_k: it has cleared the region
           fence k sweeps.
  A state of the product is marked when the part has gone and every fence is retracted and free.

Specifications
  AHEAD_k    fence k extends only while the part has not reached it (Clear -reach_k-> Blocked): a paddle
             swinging across a part knocks it off the belt or pins it;
  RELEASE_k  until the part has passed fence k (Coming -passed_k-> Past), fence k retracts only while the part
             is oriented against it (a part passes only in the target orientation: a fence retracted ahead of it,
             or under it while it turns, lets it by unchecked); the last fence, with no sweep left, also lets a
             misoriented part go (else the belt would press it there for ever: a jam); states: HOLD_k's × Coming,
             Past;
  SWEEP_k    fence k sweeps only while its part is misoriented (a sweep turns an oriented part away) and fence
             k + 1 is extended to catch it (a sweep alone leaves the part short of the turn); the last fence
             never sweeps.
Uncontrollable: arrive, contact_k, lost_k, oriented_k, misoriented_k, reach_k, passed_k.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

HOLDING = ("Touch", "Oriented", "Misoriented")
"""HOLD_k's states with the part touching fence k."""


def fence(k: int) -> Automaton:
    """FENCE_k (module docstring)."""
    ext, ret, swp = f"extend_{k}", f"retract_{k}", f"sweep_{k}"
    t = [("Retracted", ext, "Extended"), ("Extended", ret, "Retracted"), ("Extended", swp, "Retracted")]
    return Automaton.build(f"FENCE_{k}", {ext: True, ret: True, swp: True}, t, "Retracted", ["Retracted"],
                           states=["Retracted", "Extended"])


def _hold_transitions(k: int) -> list[tuple[str, str, str]]:
    con, lost, ori, mis = f"contact_{k}", f"lost_{k}", f"oriented_{k}", f"misoriented_{k}"
    t = [("Free", con, "Touch")]
    t += [(s, ori, "Oriented") for s in HOLDING] + [(s, mis, "Misoriented") for s in HOLDING]
    t += [(s, lost, "Free") for s in HOLDING]
    return t


def _hold_events(k: int) -> dict[str, bool]:
    return {f"{e}_{k}": False for e in ("contact", "lost", "oriented", "misoriented")}


def hold(k: int) -> Automaton:
    """HOLD_k (module docstring)."""
    return Automaton.build(f"HOLD_{k}", _hold_events(k), _hold_transitions(k), "Free", ["Free"],
                           states=["Free", *HOLDING])


def part(fences: int) -> Automaton:
    """PART (module docstring)."""
    ev = {"arrive": False, **{f"reach_{k}": False for k in range(1, fences + 1)},
          **{f"passed_{k}": False for k in range(1, fences + 1)}}
    t = [("Waiting", "arrive", "Up_1")]
    for k in range(1, fences + 1):
        t.append((f"Up_{k}", f"reach_{k}", f"At_{k}"))
        t.append((f"At_{k}", f"passed_{k}", f"Up_{k + 1}" if k < fences else "Gone"))
    states = ["Waiting"] + [s for k in range(1, fences + 1) for s in (f"Up_{k}", f"At_{k}")] + ["Gone"]
    return Automaton.build("PART", ev, t, "Waiting", ["Gone"], states=states)


def ahead_spec(k: int) -> Automaton:
    """AHEAD_k: extend_k only before reach_k."""
    ext, reach = f"extend_{k}", f"reach_{k}"
    t = [("Clear", ext, "Clear"), ("Clear", reach, "Blocked")]
    return Automaton.build(f"AHEAD_{k}", {ext: True, reach: False}, t, "Clear", ["Clear", "Blocked"],
                           states=["Clear", "Blocked"])


def release_spec(k: int, fences: int) -> Automaton:
    """RELEASE_k: retract_k once passed_k, before it only in HOLD_k's Oriented (the last fence: also
    Misoriented); states ``HOLD.Coming`` and ``HOLD.Past``."""
    ret, passed = f"retract_{k}", f"passed_{k}"
    holds = ("Free", *HOLDING)
    t = [(f"{s}.{w}", e, f"{d}.{w}") for s, e, d in _hold_transitions(k) for w in ("Coming", "Past")]
    t += [(f"{h}.Coming", passed, f"{h}.Past") for h in holds]
    t += [(f"{h}.Coming", ret, f"{h}.Coming") for h in ("Oriented",) + (("Misoriented",) if k == fences else ())]
    t += [(f"{h}.Past", ret, f"{h}.Past") for h in holds]
    states = [f"{h}.{w}" for w in ("Coming", "Past") for h in holds]
    return Automaton.build(f"RELEASE_{k}", {**_hold_events(k), passed: False, ret: True}, t, "Free.Coming", states,
                           states=states)


def sweep_spec(k: int, fences: int) -> Automaton:
    """SWEEP_k: sweep_k only in HOLD_k's Misoriented with FENCE_{k+1} Extended (states: HOLD_k's state, then
    the next fence's, R or E); the last fence's: one state, sweep_N never."""
    swp = f"sweep_{k}"
    if k == fences:
        return Automaton.build(f"SWEEP_{k}", {swp: True}, [], "Never", ["Never"], states=["Never"])
    ext, ret, nxt = (f"{e}_{k + 1}" for e in ("extend", "retract", "sweep"))
    states = [f"{h}.{f}" for h in ("Free", *HOLDING) for f in "RE"]
    t = [(f"{s}.{f}", e, f"{d}.{f}") for s, e, d in _hold_transitions(k) for f in "RE"]
    t += [(f"{h}.R", ext, f"{h}.E") for h in ("Free", *HOLDING)]
    t += [(f"{h}.E", e, f"{h}.R") for h in ("Free", *HOLDING) for e in (ret, nxt)]
    t.append(("Misoriented.E", swp, "Misoriented.E"))
    ev = {**_hold_events(k), swp: True, ext: True, ret: True, nxt: True}
    return Automaton.build(f"SWEEP_{k}", ev, t, "Free.R", states, states=states)


def part_feeder_problem(fences: int = 2) -> Problem:
    """Plant (N fences, their contacts, the part) and specifications (module docstring) for N = ``fences``."""
    if fences < 1:
        raise ValueError(f"the part feeder needs at least one fence, not {fences}")
    ids = range(1, fences + 1)
    plants = [fence(k) for k in ids] + [hold(k) for k in ids] + [part(fences)]
    specs = [ahead_spec(k) for k in ids] + [release_spec(k, fences) for k in ids]
    specs += [sweep_spec(k, fences) for k in ids]
    return Problem(plants, specs)
