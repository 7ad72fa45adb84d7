"""Cooperative transport: N planar mobile robots dock on a common object and push it to a goal.

Robot i has a docking slot on the object's rear face; it reaches it from its depot along a route of waypoints
(depot, lane-out, pre-stage, staging, slot) and backs off along the same route to its *safe stop* (its staging
point once it is in its lane, else its depot). The team pushes with the docked robots.

Plant components (Σc: commands, Σu: detections from the physics; * = marked)
  ROBOT_i    Idle* -dock_i-> Docking -contact_i-> Docked -undock_i-> Leaving -lost_i-> Returning -home_i-> Idle;
             Docked -lost_i-> Docking (the robot seeks its slot again); Docking -undock_i-> Returning; Returning
             -dock_i-> Docking; stop halts a robot that is on its way: Docking, Returning -stop-> Halted, from
             which dock_i (Docking), undock_i (Returning, back to its safe stop) or contact_i (Docked: halted at
             its slot) go on; stop loops in Idle, Docked, Leaving and Halted. Idle: at a safe stop.
  TEAM       Still* -push-> Pushing -stop-> Braking -halted-> Still; Braking -push-> Pushing; stop loops in
             Still and Braking: the docked robots drive the object toward the goal, and brake it to a halt.
  GOAL       Away -at_goal-> AtGoal* -left_goal-> Away: the object within tolerance of the goal.
  PROXIMITY  Clear* -near-> Near* -clear-> Clear: two robots closer than the near distance (any pair).
  HEADING    Aligned* -slip-> Slipping* -aligned-> Aligned: the object turned away from the pushers' heading.
  A state of the product is marked when the object is at its goal, the team still and every robot idle.

Specifications
  QUORUM     push only while at least k robots are docked (the set of docked robots: contact_i adds i; lost_i,
             undock_i remove it): pushers that do not bracket the object's centre of friction turn it away;
  STILL      never undock while the team moves (push … halted): a pusher dropped from a moving object unbalances
             it;
  NEAR_STOP  after a near-collision the next command is stop; then, until clear, only stop and undock_i (a
             robot backs off along its route);
  SLIP_STOP  after a slip the next command is stop.
Uncontrollable: contact_i, lost_i, home_i, halted, at_goal, left_goal, near, clear, slip, aligned.
"""
from __future__ import annotations

import itertools

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

ROBOT_STATES = ("Idle", "Docking", "Docked", "Leaving", "Returning", "Halted")


def default_quorum(robots: int) -> int:
    """k = N: the scene's object is unevenly loaded (its floor friction centres anywhere near its middle), and
    only the whole team brackets every place it may be."""
    return robots


def robot(i: int) -> Automaton:
    """ROBOT_i (module docstring)."""
    dock, undock, con, lost, home = (f"{k}_{i}" for k in ("dock", "undock", "contact", "lost", "home"))
    ev = {dock: True, undock: True, "stop": True, con: False, lost: False, home: False}
    t = [("Idle", dock, "Docking"), ("Idle", "stop", "Idle"),
         ("Docking", con, "Docked"), ("Docking", undock, "Returning"), ("Docking", "stop", "Halted"),
         ("Docked", lost, "Docking"), ("Docked", undock, "Leaving"), ("Docked", "stop", "Docked"),
         ("Leaving", lost, "Returning"), ("Leaving", "stop", "Leaving"),
         ("Returning", home, "Idle"), ("Returning", dock, "Docking"), ("Returning", "stop", "Halted"),
         ("Halted", dock, "Docking"), ("Halted", undock, "Returning"), ("Halted", con, "Docked"),
         ("Halted", "stop", "Halted")]
    return Automaton.build(f"ROBOT_{i}", ev, t, "Idle", ["Idle"], states=list(ROBOT_STATES))


def team() -> Automaton:
    """TEAM (module docstring)."""
    t = [("Still", "push", "Pushing"), ("Pushing", "stop", "Braking"), ("Braking", "halted", "Still"),
         ("Braking", "push", "Pushing"), ("Still", "stop", "Still"), ("Braking", "stop", "Braking")]
    return Automaton.build("TEAM", {"push": True, "stop": True, "halted": False}, t, "Still", ["Still"],
                           states=["Still", "Pushing", "Braking"])


def level(name: str, low: str, high: str, up: str, down: str, marked: list[str]) -> Automaton:
    """A detected level: ``low`` -``up``-> ``high`` -``down``-> ``low``, both events uncontrollable."""
    return Automaton.build(name, {up: False, down: False}, [(low, up, high), (high, down, low)], low, marked,
                           states=[low, high])


def quorum_spec(robots: int, k: int) -> Automaton:
    """QUORUM: the set D of docked robots (contact_i adds i, lost_i and undock_i remove it); push only where
    |D| ≥ k. State names: the robots of D in order, "none" for ∅."""
    ids = range(1, robots + 1)
    sets = [frozenset(c) for n in range(robots + 1) for c in itertools.combinations(ids, n)]
    name = lambda s: "".join(f"{i}." for i in sorted(s))[:-1] or "none"  # noqa: E731
    t = [(name(s), f"contact_{i}", name(s | {i})) for s in sets for i in ids]
    t += [(name(s), f"{e}_{i}", name(s - {i})) for s in sets for i in ids for e in ("lost", "undock")]
    t += [(name(s), "push", name(s)) for s in sets if len(s) >= k]
    ev = {**{f"contact_{i}": False for i in ids}, **{f"lost_{i}": False for i in ids},
          **{f"undock_{i}": True for i in ids}, "push": True}
    states = [name(s) for s in sets]
    return Automaton.build("QUORUM", ev, t, "none", states, states=states)


def still_spec(robots: int) -> Automaton:
    """STILL: undock_i only while the team is still (no push since it last halted)."""
    undocks = [f"undock_{i}" for i in range(1, robots + 1)]
    t = [("Still", "push", "Moving"), ("Moving", "push", "Moving"), ("Moving", "halted", "Still")]
    t += [("Still", u, "Still") for u in undocks]
    ev = {"push": True, "halted": False, **{u: True for u in undocks}}
    return Automaton.build("STILL", ev, t, "Still", ["Still", "Moving"], states=["Still", "Moving"])


def _commands(robots: int) -> list[str]:
    return (["push", "stop"] + [f"dock_{i}" for i in range(1, robots + 1)]
            + [f"undock_{i}" for i in range(1, robots + 1)])


def near_stop_spec(robots: int) -> Automaton:
    """NEAR_STOP: Clear (every command) -near-> Alarm (stop only) -stop-> Halted (stop, undock_i) -clear->
    Clear; Alarm -clear-> Clear."""
    cmds = _commands(robots)
    t = [("Clear", c, "Clear") for c in cmds]
    t += [("Clear", "near", "Alarm"), ("Alarm", "stop", "Halted"), ("Alarm", "clear", "Clear"),
          ("Halted", "clear", "Clear"), ("Halted", "stop", "Halted")]
    t += [("Halted", f"undock_{i}", "Halted") for i in range(1, robots + 1)]
    ev = {"near": False, "clear": False, **{c: True for c in cmds}}
    states = ["Clear", "Alarm", "Halted"]
    return Automaton.build("NEAR_STOP", ev, t, "Clear", states, states=states)


def slip_stop_spec(robots: int) -> Automaton:
    """SLIP_STOP: Ok (every command) -slip-> Alarm (stop only) -stop-> Ok; Alarm -aligned-> Ok."""
    cmds = _commands(robots)
    t = [("Ok", c, "Ok") for c in cmds]
    t += [("Ok", "slip", "Alarm"), ("Ok", "aligned", "Ok"), ("Alarm", "stop", "Ok"), ("Alarm", "aligned", "Ok")]
    ev = {"slip": False, "aligned": False, **{c: True for c in cmds}}
    return Automaton.build("SLIP_STOP", ev, t, "Ok", ["Ok", "Alarm"], states=["Ok", "Alarm"])


def transport_problem(robots: int = 4, quorum: int | None = None) -> Problem:
    """Plant (``robots`` robots, team, goal, proximity, heading) and specifications (module docstring) with
    k = ``quorum`` (None: :func:`default_quorum`), 1 ≤ k ≤ N."""
    if robots < 1:
        raise ValueError(f"the transport needs at least one robot, not {robots}")
    k = default_quorum(robots) if quorum is None else quorum
    if not 1 <= k <= robots:
        raise ValueError(f"the quorum k must be in 1 … {robots}, not {k}")
    plants = [robot(i) for i in range(1, robots + 1)]
    plants += [team(), level("GOAL", "Away", "AtGoal", "at_goal", "left_goal", ["AtGoal"]),
               level("PROXIMITY", "Clear", "Near", "near", "clear", ["Clear", "Near"]),
               level("HEADING", "Aligned", "Slipping", "slip", "aligned", ["Aligned", "Slipping"])]
    specs = [quorum_spec(robots, k), still_spec(robots), near_stop_spec(robots), slip_stop_spec(robots)]
    return Problem(plants, specs)
