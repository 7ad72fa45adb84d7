"""The seed's example (000_79ac231c5b6498f8.txt, §3): N agents grasp a planar object and re-orient it.

Plant components (Σc: commands, Σu: detections from the physics)
  AGENT_i   Free* -approach_i-> Approaching -contact_made_i-> Contact; Approaching -misaligned_i-> Misaligned;
            Approaching -retract_i-> Free; Misaligned -realign_i-> Approaching; Misaligned -retract_i-> Free;
            Contact -retract_i-> Leaving -contact_break_i-> Free; Contact -contact_break_i-> Approaching (contact
            lost); Contact -relocate_i-> Relocating -relocated_i-> Contact; Relocating -misaligned_i-> Misaligned;
            Contact -workspace_i-> Limit (constraint work-space); Limit -relocate_i-> Relocating;
            Limit -retract_i-> Leaving; Limit -contact_break_i-> Approaching (the object turns away from a
            finger held back at its limit).
  CONTACTS  number of agents in contact, 0..N (contact_made/relocated add one, contact_break/relocate remove
            one); force_closure is possible only with ≥ 3 contacts (a planar grasp needs rank 3).
  GRASP     Loose* -force_closure-> Held -no_force_closure-> Loose; Held -unstable_contact-> Slip
            -adjust_grasp-> Held; Slip -no_force_closure-> Loose; a slip in a loose grasp changes nothing.
  TASK      Idle -rotate-> Turning (rotate repeats) -reoriented-> Done*  (the object's orientation reached).
  (* = marked; a state of the product is marked when every component is: the object re-oriented and released.)

Specifications (the legal behaviours of the seed, plus "rotate only while in force closure")
  (i)   ORDER_j, j < N: agent N approaches only after agent j has (since agent N last retracted);
  (ii)  RELOC_N: at most two consecutive failed relocation attempts of agent N (success or retract resets);
  (iii) ADJUST: after a slip at most two grasp adjustments (reset by a new grasp or by a rotation);
  (iv)  ROTATE_FC: rotate only while the grasp is in force closure;
  (v)   LIFT_HOLD (optional, the simulated scenario's): no finger retracts or relocates while the object is lifted
        (from the first rotate until reoriented) — measured in the physics: a side or bottom finger leaving a
        four-finger grasp in the air drops the object.
Uncontrollable: contact_made_i, contact_break_i, relocated_i, misaligned_i, workspace_i, force_closure,
no_force_closure, unstable_contact, reoriented.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

GLOBAL_EVENTS = {"force_closure": False, "no_force_closure": False, "unstable_contact": False,
                 "adjust_grasp": True, "rotate": True, "reoriented": False}


def agent_events(i: int) -> dict[str, bool]:
    """Agent i's events: name → controllable."""
    return {f"approach_{i}": True, f"retract_{i}": True, f"relocate_{i}": True, f"realign_{i}": True,
            f"contact_made_{i}": False, f"contact_break_{i}": False, f"relocated_{i}": False,
            f"misaligned_{i}": False, f"workspace_{i}": False}


def agent(i: int) -> Automaton:
    e = {k.rsplit("_", 1)[0]: k for k in agent_events(i)}
    t = [("Free", e["approach"], "Approaching"),
         ("Approaching", e["contact_made"], "Contact"), ("Approaching", e["misaligned"], "Misaligned"),
         ("Approaching", e["retract"], "Free"),
         ("Misaligned", e["realign"], "Approaching"), ("Misaligned", e["retract"], "Free"),
         ("Contact", e["retract"], "Leaving"), ("Leaving", e["contact_break"], "Free"),
         ("Contact", e["contact_break"], "Approaching"),
         ("Contact", e["relocate"], "Relocating"), ("Relocating", e["relocated"], "Contact"),
         ("Relocating", e["misaligned"], "Misaligned"),
         ("Contact", e["workspace"], "Limit"), ("Limit", e["relocate"], "Relocating"),
         ("Limit", e["retract"], "Leaving"), ("Limit", e["contact_break"], "Approaching")]
    return Automaton.build(f"AGENT_{i}", agent_events(i), t, "Free", ["Free"])


def contacts(n: int, closure_threshold: int = 3) -> Automaton:
    """Counts agents in contact; force_closure needs ≥ ``closure_threshold`` contacts."""
    events = {"force_closure": False, "no_force_closure": False}
    t = []
    for i in range(1, n + 1):
        events.update({f"contact_made_{i}": False, f"relocated_{i}": False, f"contact_break_{i}": False,
                       f"relocate_{i}": True})
    for k in range(n + 1):
        for i in range(1, n + 1):
            if k < n:
                t += [(str(k), f"contact_made_{i}", str(k + 1)), (str(k), f"relocated_{i}", str(k + 1))]
            if k > 0:
                t += [(str(k), f"contact_break_{i}", str(k - 1)), (str(k), f"relocate_{i}", str(k - 1))]
        t.append((str(k), "no_force_closure", str(k)))
        if k >= closure_threshold:
            t.append((str(k), "force_closure", str(k)))
    return Automaton.build("CONTACTS", events, t, "0", ["0"], states=[str(k) for k in range(n + 1)])


def grasp() -> Automaton:
    ev = {k: GLOBAL_EVENTS[k] for k in ("force_closure", "no_force_closure", "unstable_contact", "adjust_grasp")}
    t = [("Loose", "force_closure", "Held"), ("Held", "no_force_closure", "Loose"),
         ("Held", "unstable_contact", "Slip"), ("Slip", "adjust_grasp", "Held"),
         ("Slip", "no_force_closure", "Loose"), ("Loose", "unstable_contact", "Loose"),
         ("Slip", "unstable_contact", "Slip")]
    return Automaton.build("GRASP", ev, t, "Loose", ["Loose"])


def task() -> Automaton:
    t = [("Idle", "rotate", "Turning"), ("Turning", "rotate", "Turning"), ("Turning", "reoriented", "Done")]
    return Automaton.build("TASK", {"rotate": True, "reoriented": False}, t, "Idle", ["Done"])


def order_spec(j: int, last: int) -> Automaton:
    """(i): approach_last only after approach_j, since agent ``last`` last retracted."""
    a, al, r = f"approach_{j}", f"approach_{last}", f"retract_{last}"
    t = [("wait", a, "ok"), ("ok", a, "ok"), ("ok", al, "ok"), ("ok", r, "wait"), ("wait", r, "wait")]
    return Automaton.build(f"ORDER_{j}", {a: True, al: True, r: True}, t, "wait", ["wait", "ok"])


def relocation_spec(i: int, attempts: int = 2) -> Automaton:
    """(ii): at most ``attempts`` consecutive failed relocations of agent i.

    States (f, a): f failed attempts in a row, a = 1 while a relocation is under way.  relocate_i starts one;
    misaligned_i during it is a failure; relocated_i (success) and retract_i reset f.  A failure beyond
    ``attempts`` is illegal: since misaligned_i is uncontrollable, the supervisor must stop agent i from
    *starting* an attempt it might fail, which supC derives (the specification itself never disables
    relocate_i).
    """
    rel, ok, bad, r = f"relocate_{i}", f"relocated_{i}", f"misaligned_{i}", f"retract_{i}"
    t = []
    for f in range(attempts + 1):
        idle, busy = f"{f}", f"{f}*"
        t += [(idle, rel, busy), (idle, bad, idle), (idle, r, "0"), (idle, ok, "0"),
              (busy, ok, "0"), (busy, r, "0")]
        if f < attempts:
            t.append((busy, bad, str(f + 1)))
    states = [s for f in range(attempts + 1) for s in (f"{f}", f"{f}*")]
    return Automaton.build(f"RELOC_{i}", {rel: True, ok: False, bad: False, r: True}, t, "0", states,
                           states=states)


def adjustment_spec(attempts: int = 2) -> Automaton:
    """(iii): at most ``attempts`` adjust_grasp after a slip; a new grasp or a rotation resets the count."""
    t = []
    for k in range(attempts + 1):
        if k < attempts:
            t.append((str(k), "adjust_grasp", str(k + 1)))
        t += [(str(k), "force_closure", "0"), (str(k), "rotate", "0"), (str(k), "unstable_contact", str(k))]
    states = [str(k) for k in range(attempts + 1)]
    ev = {"adjust_grasp": True, "force_closure": False, "rotate": True, "unstable_contact": False}
    return Automaton.build("ADJUST", ev, t, "0", states, states=states)


def rotate_spec() -> Automaton:
    """(iv): rotate only in force closure (tracks force_closure / adjust_grasp vs loss and slip)."""
    t = [("Open", "force_closure", "Closed"), ("Closed", "force_closure", "Closed"),
         ("Closed", "no_force_closure", "Open"), ("Open", "no_force_closure", "Open"),
         ("Closed", "unstable_contact", "Open"), ("Open", "unstable_contact", "Open"),
         ("Open", "adjust_grasp", "Closed"), ("Closed", "adjust_grasp", "Closed"),
         ("Closed", "rotate", "Closed")]
    ev = {k: GLOBAL_EVENTS[k] for k in ("force_closure", "no_force_closure", "unstable_contact", "adjust_grasp",
                                        "rotate")}
    return Automaton.build("ROTATE_FC", ev, t, "Open", ["Open", "Closed"])


def lift_hold_spec(n: int) -> Automaton:
    """(v): retract_i and relocate_i only while the object is down: before the first rotate (which lifts it) or
    after reoriented."""
    leave = [f"{k}_{i}" for i in range(1, n + 1) for k in ("retract", "relocate")]
    t = [("Down", e, "Down") for e in leave] + [("Down", "rotate", "Up"), ("Up", "rotate", "Up"),
                                                   ("Up", "reoriented", "Down"), ("Down", "reoriented", "Down")]
    ev = {**{e: True for e in leave}, "rotate": True, "reoriented": False}
    return Automaton.build("LIFT_HOLD", ev, t, "Down", ["Down", "Up"])


def manipulation_problem(n_agents: int = 4, lift_hold: bool = False) -> Problem:
    """Plant (agents, contact counter, grasp, task) and specifications (i)–(iv) for ``n_agents`` ≥ 3 agents, and
    (v) with ``lift_hold``."""
    if n_agents < 3:
        raise ValueError("the example needs at least 3 agents (force closure needs 3 contacts)")
    plants = [agent(i) for i in range(1, n_agents + 1)] + [contacts(n_agents), grasp(), task()]
    specs = [order_spec(j, n_agents) for j in range(1, n_agents)]
    specs += [relocation_spec(n_agents), adjustment_spec(), rotate_spec()]
    if lift_hold:
        specs.append(lift_hold_spec(n_agents))
    return Problem(plants, specs)
