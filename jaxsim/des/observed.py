"""Compile a supervisor under partial observation (:func:`symsup.observation.supervise`) into :class:`DESTables`.

The supervisor S of an :class:`~symsup.observation.ObservedSupervisor` acts on observations only: its state is
the observer class y of K's recognizer, the set of states K̄ may be in after what was seen. It is compiled like a
reduced supervisor (:func:`jaxsim.des.compile.compile_reduced`): one more component, last, whose state y is read
alongside the plant's, and Ψ a table over y alone:

- y moves on **observable** events only: y' = next[y, σ] for σ ∈ Σo, y' = y for σ ∈ Σuo (the component
  self-loops every unobservable event, so the runtime applies every event to every component and the plant
  components still see all of them, while y is blind to the hidden ones);
- Ψ(σ, q) = enabled[y, σ] for σ ∈ Σc (some state of class y allows σ), 1 for σ ∈ Σu.

The component is total, so it never refuses an event (it is of the plant kind, but no plant move depends on it)
and counts no violation: the specification components of the model still count every violation, against the
full specification. An observable event that class y does not expect (``next[y, σ] = −1``) sends y to one more
state, :data:`LOST` (``num_classes``), absorbing and unmarked, where Ψ enables no controllable event: the
supervisor's belief is contradicted and it stops commanding. For K controllable and observable (and so for every
supervisor ``supervise`` returns) the closed loop never reaches it: an uncontrollable σ after s ∈ K̄ with
sσ ∈ L(G) stays in K̄, whose state is a member of y; a controllable one is fired only where Ψ(y) enables it,
i.e. where some member, and so the observer, has σ. Marked: y ∈ Ym where the class holds a state of K.

A supervisor built from another recognizer — e.g. the full-observation K* under a projection
(:func:`naive_supervisor`, which is *not* observable in general) — compiles the same way; then y is the observer
of K* fed with the observed events only, and the closed loop may violate the specification (the specification
components count it) or reach :data:`LOST`.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from typing import Literal

import numpy as np

from jaxsim.des.compile import tables_over_last
from jaxsim.des.components import Components, StateMap, des_components
from jaxsim.des.tables import DENSE_MAX_BYTES, DESTables
from symsup.observation import ObservedSupervisor, supervise
from symsup.observation.checks import observable_mask

OBSERVER = "OBSERVER"
"""The name of the observer component."""

LOST = "lost"
"""The name of the observer's extra state (its index is the number of classes)."""


@dataclasses.dataclass(frozen=True)
class ObservedMap(StateMap):
    """q = (q_base, y): y is not a function of the model state (it depends on what was observed), so only
    DES → model states are defined."""

    base: StateMap

    def des_states(self, rows: np.ndarray) -> np.ndarray:
        raise NotImplementedError("the observer's state y is not a function of the model state: it depends on the "
                                  "observations that led there")

    def model_states(self, q: np.ndarray) -> np.ndarray:
        return self.base.model_states(np.asarray(q)[:, :-1])


def observer_table(observed: ObservedSupervisor, model_events: Iterable[str]) -> tuple[np.ndarray, np.ndarray,
                                                                                        np.ndarray]:
    """The observer component over ``model_events`` (by name): ``next`` int32[n + 1, |Σ|] (row n = :data:`LOST`),
    ``allowed`` bool[n + 1, |Σ|] (Ψ before Σu is added) and ``marked`` bool[n + 1]."""
    if observed.empty:
        raise ValueError("the partial-observation supervisor is empty (no behaviour survives): nothing to compile")
    obs, names = observed.observer, list(model_events)
    index = observed.problem.event_index
    unknown = [n for n in names if n not in index]
    if unknown:
        raise ValueError(f"model events the supervisor's problem does not have: {', '.join(unknown)}")
    cols = np.array([index[n] for n in names], dtype=np.int64)
    n = obs.num_classes
    shown = observed.plant.observable[cols]
    stay = np.arange(n + 1, dtype=np.int32)[:, None]
    nxt = np.where(shown[None, :], np.append(obs.next[:, cols], np.full((1, len(cols)), -1), axis=0), stay)
    nxt = np.where(nxt < 0, n, nxt).astype(np.int32)            # an unexpected observation: LOST
    nxt[n] = n
    allowed = np.zeros((n + 1, len(cols)), dtype=bool)
    allowed[:n] = observed.enabled[:, cols]
    marked = np.array([bool(observed.recognizer.marked[m].any()) for m in obs.members] + [False])
    return nxt, allowed, marked


def with_observer(comps: Components, observed: ObservedSupervisor, size: int | None = None) -> Components:
    """``comps`` and the observer y (:func:`observer_table`) as one more component, last: total, of the plant
    kind (it refuses nothing), q0 = class 0, marked where the class holds a state of K. ``size``: |Y| padded to
    this many states (≥ classes + 1) by unreachable ones (``pad<k>``: self-loops, unmarked, Ψ enables no
    controllable event), so that supervisors of different sizes share array shapes and one compiled program."""
    nxt_y, _, marked_y = observer_table(observed, comps.events)
    classes = nxt_y.shape[0]                     # the classes and LOST
    ny = classes if size is None else int(size)
    if ny < classes:
        raise ValueError(f"the observer has {classes} states (LOST included), more than size={ny}")
    pad = np.repeat(np.arange(classes, ny, dtype=np.int32)[:, None], len(comps.events), axis=1)
    nxt_y, marked_y = np.concatenate([nxt_y, pad]), np.concatenate([marked_y, np.zeros(ny - classes, bool)])
    width = max(int(comps.next.shape[1]), ny)
    nxt = np.full((comps.next.shape[0] + 1, width, len(comps.events)), -1, dtype=np.int32)
    nxt[:-1, :comps.next.shape[1]] = comps.next
    nxt[-1, :ny] = nxt_y
    marked = np.zeros(nxt.shape[:2], dtype=bool)
    marked[:-1, :comps.marked.shape[1]] = comps.marked
    marked[-1, :ny] = marked_y
    states = tuple(f"y{c}" for c in range(classes - 1)) + (LOST,) + tuple(f"pad{k}" for k in range(ny - classes))
    return dataclasses.replace(
        comps, names=comps.names + (OBSERVER,), locations=comps.locations + (states,),
        sizes=np.append(comps.sizes, ny).astype(np.int64), next=nxt, plant=np.append(comps.plant, True),
        marked=marked, initial=np.append(comps.initial, 0).astype(np.int32), state_map=ObservedMap(comps.state_map))


def observed_components(observed: ObservedSupervisor, size: int | None = None) -> Components:
    """The location components of the supervisor's problem (plants, then specifications) and its observer
    (``size``: as for :func:`with_observer`)."""
    return with_observer(des_components(observed.problem.efa), observed, size)


def compile_observed(observed: ObservedSupervisor, form: Literal["auto", "dense", "nodes"] = "auto",
                     dense_max_bytes: int = DENSE_MAX_BYTES, components: Components | None = None) -> DESTables:
    """The :class:`DESTables` of a supervisor under partial observation (module docstring): the components of
    its problem (``components``: those already built by :func:`observed_components`, the observer last) and
    Ψ(σ, q) = enabled[y, σ] for σ ∈ Σc, a table over y alone; ``form`` and ``dense_max_bytes`` as for
    :func:`jaxsim.des.compile_supervisor`."""
    if form not in ("auto", "dense", "nodes"):
        raise ValueError(f"unknown table form {form!r} (choose from auto, dense, nodes)")
    comps = observed_components(observed) if components is None else components
    if comps.names[-1] != OBSERVER:
        raise ValueError("the components do not end with the observer (build them with observed_components)")
    nxt_y, allowed, _ = observer_table(observed, comps.events)
    ny = int(comps.sizes[-1])
    pads = tuple(f"pad{k}" for k in range(ny - allowed.shape[0]))
    if ny < allowed.shape[0] or comps.locations[-1][allowed.shape[0] - 1:] != (LOST,) + pads \
            or not np.array_equal(comps.next[-1, :allowed.shape[0]], nxt_y):
        raise ValueError(f"the components' observer has {ny} states ({ny - 1} classes or padding) and is not this "
                         f"supervisor's ({allowed.shape[0] - 1} classes)")
    allowed = np.concatenate([allowed, np.zeros((ny - allowed.shape[0], allowed.shape[1]), bool)])
    return tables_over_last(comps, allowed, form, dense_max_bytes)


def observed_tables(observed: ObservedSupervisor, form: Literal["auto", "dense", "nodes"] = "auto",
                    size: int | None = None) -> tuple[Components, DESTables]:
    """Both at once: :func:`observed_components` (``size``: the observer padded) and :func:`compile_observed`."""
    comps = observed_components(observed, size)
    return comps, compile_observed(observed, form, components=comps)


def naive_supervisor(problem, unobservable: Iterable[str], full: ObservedSupervisor | None = None
                     ) -> ObservedSupervisor:
    """The full-observation supervisor K* = supC(E, G) run on observations only: K*'s recognizer with Σuo =
    ``unobservable``, its observer the supervisor's state, Ψ(y) = the controllable events some state of y allows.
    Correct only where K* is observable (:func:`symsup.observation.sensors.select_sensors`); otherwise the closed
    loop may leave K* (the deliberately bad choice of a sensor set). ``full``: ``supervise(problem, (),
    "relative")`` when already computed."""
    if full is None:
        full = full_observation_supervisor(problem)
    elif full.unobservable_events or full.problem is not problem:
        raise ValueError("full: the full-observation supervisor of the same problem")
    mask = observable_mask(problem, unobservable)
    plant = dataclasses.replace(full.plant, observable=mask)
    k = dataclasses.replace(full.recognizer, observable=mask)
    return ObservedSupervisor(problem, plant, k, "naive", dict(full.stats))


def full_observation_supervisor(problem) -> ObservedSupervisor:
    """K* = supC(E, G) with every event observed, as an :class:`ObservedSupervisor` (its observer classes
    singletons): ``supervise(problem, ())``, which needs no observability fixpoint when nothing is hidden."""
    return supervise(problem, ())
