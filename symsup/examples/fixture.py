"""A reconfigurable fixture (the seed's "constraining agents hold an object in force closure"): three locators
and C clamps hold a planar part through a machining load sequence.

Agents 1–3 are the locators of the planar 3-2-1 principle (two on one face, one on the next), agents 4 … 3 + C
the clamps that press the part against them. Each agent has one degree of freedom (a slide along its face's
normal) and a contact sensor.

Plant components (Σc: commands, Σu: detections from the physics; * = marked)
  LOCATOR_i  Retracted* -advance_i-> Moving -located_i-> AtStop -contact_i-> Touching -lost_i-> AtStop;
             Moving -contact_i-> Pressing (the part met before the stop; the locator pushes it there)
             -located_i-> Touching, Pressing -lost_i-> Moving; retract_i: Moving, AtStop → Retracted, Pressing,
             Touching → Leaving -lost_i-> Retracted. AtStop and Touching are the locator at its stop: they are
             entered by located_i only.
  CLAMP_j    Retracted* -advance_j-> Approaching -contact_j-> Touching -clamp_j-> Clamped -release_j-> Touching;
             Touching -lost_j-> Approaching; retract_j: Approaching → Retracted, Touching → Leaving -lost_j->
             Retracted.
  CLOSURE    Open* -closure-> Closed* -no_closure-> Open: the touching contacts' wrenches positively span the
             plane's wrench space (force closure, judged by the physics).
  JOB        Idle -start-> Running -load_on-> Loaded -load_off-> Running -job_done-> Done*: the machining job's
             load sequence (its timing is the physics').
  A state of the product is marked when the job is done and every agent retracted.

Specifications
  LOCATE_i   a clamp closes (clamp_j) only while locator i is at its stop (since located_i, until retract_i);
  CLAMPED    the number of closed clamps; a locator retracts only while no clamp is closed, and the job starts
             only with every clamp closed;
  START_FC   the job starts only in force closure;
  SEATED     the job starts only with the part on every locator (contact_i since its last lost_i): force
             closure alone holds a part that friction stopped short of a locator, and the passes then creep it;
  HOLD_JOB   no clamp releases and no agent retracts while the job runs (start … job_done);
  RECLAMP    at most ``reclamps`` clamp releases before the job (re-clamping wears the part's surface).
Uncontrollable: located_i, contact_*, lost_*, closure, no_closure, load_on, load_off, job_done.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

LOCATORS = 3
"""Agents 1–3: the planar 3-2-1 locating principle (two locators fix a face's line, one the position along it)."""


def clamp_ids(clamps: int) -> range:
    """The clamps' agent numbers: 4 … 3 + ``clamps``."""
    return range(LOCATORS + 1, LOCATORS + 1 + clamps)


def locator(i: int) -> Automaton:
    """LOCATOR_i (module docstring)."""
    adv, ret, loc, con, lost = (f"{k}_{i}" for k in ("advance", "retract", "located", "contact", "lost"))
    ev = {adv: True, ret: True, loc: False, con: False, lost: False}
    t = [("Retracted", adv, "Moving"), ("Moving", loc, "AtStop"), ("Moving", con, "Pressing"),
         ("Pressing", lost, "Moving"), ("Pressing", loc, "Touching"),
         ("AtStop", con, "Touching"), ("Touching", lost, "AtStop"),
         ("Moving", ret, "Retracted"), ("AtStop", ret, "Retracted"), ("Pressing", ret, "Leaving"),
         ("Touching", ret, "Leaving"), ("Leaving", lost, "Retracted")]
    return Automaton.build(f"LOCATOR_{i}", ev, t, "Retracted", ["Retracted"],
                           states=["Retracted", "Moving", "Pressing", "AtStop", "Touching", "Leaving"])


def clamp(j: int) -> Automaton:
    """CLAMP_j (module docstring)."""
    adv, ret, cl, rel, con, lost = (f"{k}_{j}" for k in ("advance", "retract", "clamp", "release", "contact",
                                                           "lost"))
    ev = {adv: True, ret: True, cl: True, rel: True, con: False, lost: False}
    t = [("Retracted", adv, "Approaching"), ("Approaching", con, "Touching"), ("Touching", cl, "Clamped"),
         ("Clamped", rel, "Touching"), ("Touching", lost, "Approaching"), ("Approaching", ret, "Retracted"),
         ("Touching", ret, "Leaving"), ("Leaving", lost, "Retracted")]
    return Automaton.build(f"CLAMP_{j}", ev, t, "Retracted", ["Retracted"],
                           states=["Retracted", "Approaching", "Touching", "Clamped", "Leaving"])


def closure() -> Automaton:
    """CLOSURE (module docstring)."""
    return Automaton.build("CLOSURE", {"closure": False, "no_closure": False},
                           [("Open", "closure", "Closed"), ("Closed", "no_closure", "Open")], "Open",
                           ["Open", "Closed"])


def job() -> Automaton:
    """JOB (module docstring)."""
    ev = {"start": True, "load_on": False, "load_off": False, "job_done": False}
    t = [("Idle", "start", "Running"), ("Running", "load_on", "Loaded"), ("Loaded", "load_off", "Running"),
         ("Running", "job_done", "Done")]
    return Automaton.build("JOB", ev, t, "Idle", ["Done"], states=["Idle", "Running", "Loaded", "Done"])


def locate_spec(i: int, clamps: int) -> Automaton:
    """LOCATE_i: clamp_j only while locator i is at its stop (located_i … retract_i)."""
    closes = [f"clamp_{j}" for j in clamp_ids(clamps)]
    loc, ret = f"located_{i}", f"retract_{i}"
    t = [("Away", loc, "Set"), ("Set", loc, "Set"), ("Set", ret, "Away"), ("Away", ret, "Away")]
    t += [("Set", c, "Set") for c in closes]
    return Automaton.build(f"LOCATE_{i}", {loc: False, ret: True, **{c: True for c in closes}}, t, "Away",
                           ["Away", "Set"])


def clamped_spec(clamps: int) -> Automaton:
    """CLAMPED: k closed clamps; retract_i (locators) only at k = 0, start only at k = ``clamps``."""
    ids = clamp_ids(clamps)
    ev = {**{f"clamp_{j}": True for j in ids}, **{f"release_{j}": True for j in ids},
          **{f"retract_{i}": True for i in range(1, LOCATORS + 1)}, "start": True}
    t = []
    for k in range(clamps + 1):
        if k < clamps:
            t += [(str(k), f"clamp_{j}", str(k + 1)) for j in ids]
        if k > 0:
            t += [(str(k), f"release_{j}", str(k - 1)) for j in ids]
    t += [("0", f"retract_{i}", "0") for i in range(1, LOCATORS + 1)]
    t.append((str(clamps), "start", str(clamps)))
    states = [str(k) for k in range(clamps + 1)]
    return Automaton.build("CLAMPED", ev, t, "0", states, states=states)


def start_spec() -> Automaton:
    """START_FC: start only in force closure."""
    t = [("Open", "closure", "Closed"), ("Closed", "no_closure", "Open"), ("Closed", "start", "Closed")]
    return Automaton.build("START_FC", {"closure": False, "no_closure": False, "start": True}, t, "Open",
                           ["Open", "Closed"])


def seated_spec() -> Automaton:
    """SEATED: start only while every locator touches the part (the set of touching locators, by contact_i and
    lost_i)."""
    import itertools

    ids = range(1, LOCATORS + 1)
    subsets = [frozenset(c) for k in range(LOCATORS + 1) for c in itertools.combinations(ids, k)]
    name = lambda s: "".join(str(i) for i in sorted(s)) or "none"  # noqa: E731
    t = [(name(s), f"contact_{i}", name(s | {i})) for s in subsets for i in ids if i not in s]
    t += [(name(s), f"lost_{i}", name(s - {i})) for s in subsets for i in ids if i in s]
    t.append((name(frozenset(ids)), "start", name(frozenset(ids))))
    ev = {**{f"contact_{i}": False for i in ids}, **{f"lost_{i}": False for i in ids}, "start": True}
    states = [name(s) for s in subsets]
    return Automaton.build("SEATED", ev, t, "none", states, states=states)


def hold_spec(clamps: int) -> Automaton:
    """HOLD_JOB: no release_j and no retract_* between start and job_done."""
    leave = [f"release_{j}" for j in clamp_ids(clamps)]
    leave += [f"retract_{i}" for i in range(1, LOCATORS + 1 + clamps)]
    t = [("Setup", e, "Setup") for e in leave] + [("Done", e, "Done") for e in leave]
    t += [("Setup", "start", "Job"), ("Job", "job_done", "Done")]
    ev = {**{e: True for e in leave}, "start": True, "job_done": False}
    return Automaton.build("HOLD_JOB", ev, t, "Setup", ["Setup", "Job", "Done"])


def reclamp_spec(clamps: int, reclamps: int = 2) -> Automaton:
    """RECLAMP: at most ``reclamps`` release_j (any clamp) before start; after it releases are not counted."""
    rel = [f"release_{j}" for j in clamp_ids(clamps)]
    t = [(str(k), r, str(k + 1)) for k in range(reclamps) for r in rel]
    t += [(str(k), "start", "Job") for k in range(reclamps + 1)] + [("Job", r, "Job") for r in rel]
    states = [str(k) for k in range(reclamps + 1)] + ["Job"]
    return Automaton.build("RECLAMP", {**{r: True for r in rel}, "start": True}, t, "0", states, states=states)


def fixture_problem(clamps: int = 2, reclamps: int = 2) -> Problem:
    """Plant (three locators, ``clamps`` clamps, closure, job) and specifications (module docstring)."""
    if clamps < 1:
        raise ValueError(f"the fixture needs at least one clamp, not {clamps}")
    if reclamps < 0:
        raise ValueError(f"reclamps must be at least 0, not {reclamps}")
    plants = [locator(i) for i in range(1, LOCATORS + 1)] + [clamp(j) for j in clamp_ids(clamps)]
    plants += [closure(), job()]
    specs = [locate_spec(i, clamps) for i in range(1, LOCATORS + 1)]
    specs += [clamped_spec(clamps), start_spec(), seated_spec(), hold_spec(clamps), reclamp_spec(clamps, reclamps)]
    return Problem(plants, specs)
