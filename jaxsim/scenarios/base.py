"""The base of every scenario: a Brax environment driven by the events of a discrete-event system.

A scenario's DES is a plant G (with specifications E, which only count violations) over events Σ = Σc ∪ Σu; its
state q = (q_0, …, q_{C−1}) lives in ``state.info["des"]``. One env-step fires one controllable event σ_e ∈ Σc
(e = −1: none), then lets the plant produce its uncontrollable events σ ∈ Σu (drawn, or detected from physics).
The action is a score vector a ∈ R^{n_c (+1)}, one score per event of ``action_events`` (then, with ``idle``, one
for "fire nothing"); the event fired is e(a, q) = argmax_{σ ∈ A(q)} a_σ (:func:`select_event`), A(q) the allowed
set: here plant-enabled, under :class:`jaxsim.shield.SupervisorWrapper` plant-enabled ∧ Ψ.

Physics scenarios detect their uncontrollable events as *channels* and apply them with
:func:`apply_detections`: a detection the plant model forbids is a model mismatch (the DES refuses it and its
state is unchanged), and a later detection that undoes a refused one (its *partner*: contact made ↔ broken) is
dropped as a resynchronisation, so each disagreement with the physics counts once.
"""
from __future__ import annotations

import abc
import dataclasses
from typing import Any, ClassVar

import jax
import jax.numpy as jnp
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import Env as BraxEnv, State

from jaxsim.des import runtime
from jaxsim.des.tables import DESTables


def select_event(scores: jax.Array, allowed: jax.Array, events: jax.Array, idle: bool) -> jax.Array:
    """e = events[argmax_{i : allowed[i]} scores[i]], or −1 when nothing is allowed or (``idle``) the last score,
    the idle score, is at least every allowed one. ``scores``: float[n_c (+1)], ``allowed``: bool[n_c]."""
    n = events.shape[0]
    masked = jnp.where(allowed, scores[:n], -jnp.inf)
    best = jnp.argmax(masked)
    fire = jnp.any(allowed)
    if idle:
        fire = fire & (masked[best] > scores[n])
    return jnp.where(fire, events[best], runtime.NO_EVENT).astype(jnp.int32)


def is_fresh(pipeline_time: jax.Array) -> jax.Array:
    """An episode starts where the pipeline's clock is 0: after ``reset`` and after Brax's ``AutoResetWrapper``
    restored the first pipeline state (it does not touch ``state.info``)."""
    return pipeline_time == 0


class EventEnv(BraxEnv, abc.ABC):
    """A Brax environment driven by DES events, with the DES state in ``state.info["des"]``.

    Subclasses set ``tables`` (the default :class:`~jaxsim.des.DESTables`), ``action_events`` (int32[n_c]: the
    controllable events the action scores, in order) and ``idle`` and implement :meth:`begin` and
    :meth:`step_event`. The observation ends with the n_c-entry mask of the allowed events at the new state
    (here: plant-enabled; :class:`jaxsim.shield.SupervisorWrapper` writes its own mask there).
    """

    tables: DESTables
    action_events: jax.Array
    idle: bool

    @abc.abstractmethod
    def begin(self, state: State, tables: DESTables) -> State:
        """``state`` with its episode-local info (the DES state among it) re-initialised where the episode has
        just started (:func:`is_fresh`), unchanged otherwise. Idempotent."""

    @abc.abstractmethod
    def step_event(self, state: State, event: jax.Array, tables: DESTables | None = None) -> State:
        """One env-step firing controllable event ``event`` (−1: none) under ``tables`` (default: the env's)."""

    def plant_mask(self, tables: DESTables, q: jax.Array) -> jax.Array:
        """bool[n_c]: δ_G(σ, q) defined for the action's events."""
        return runtime.plant_enabled(tables, q)[self.action_events]

    def step(self, state: State, action: jax.Array) -> State:
        """Brax step without a shield: fire the best-scoring plant-enabled event (:func:`select_event`)."""
        state = self.begin(state, self.tables)
        mask = self.plant_mask(self.tables, state.info["des"].q)
        return self.step_event(state, select_event(action, mask, self.action_events, self.idle), self.tables)

    @property
    def action_size(self) -> int:
        return int(self.action_events.shape[0]) + int(self.idle)

    @property
    def num_action_events(self) -> int:
        return int(self.action_events.shape[0])


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class EventMap:
    """DES events ↔ a physics scenario: ``command[e]`` the physics command of event e (0: none), ``event[k]`` the
    event of detection channel k (−1: not a model event), ``partner[k]`` the channel that undoes channel k (−1:
    none)."""

    command: jax.Array
    event: jax.Array
    partner: jax.Array


def apply_detections(tables: DESTables, events: EventMap, d: runtime.DESState, detected: jax.Array,
                     pending: jax.Array) -> tuple[runtime.DESState, jax.Array, jax.Array, jax.Array]:
    """Apply the detected channels (bool[K]) in channel order, dropping echoes of pending refusals (``pending``:
    bool[K], channel k's last detection was refused); returns (DES state, pending refusals, resynchronised
    count, int32[C]: the violations of each specification among them, :func:`jaxsim.des.violated`)."""

    def one(k, carry):
        d, pending, resynced, hits = carry
        e = jnp.where(detected[k], events.event[k], -1)
        partner = jnp.maximum(events.partner[k], 0)
        echo = (e >= 0) & (events.partner[k] >= 0) & pending[partner]
        applied = jnp.where(echo, -1, e)
        nd = runtime.apply(tables, d, applied)
        refuse = nd.mismatches > d.mismatches
        pending = pending.at[k].set(jnp.where(e >= 0, refuse, pending[k]))
        pending = pending.at[partner].set(pending[partner] & ~echo)
        return nd, pending, resynced + echo, hits + runtime.violated(tables, d, applied)

    hits = jnp.zeros(d.q.shape, jnp.int32)
    return jax.lax.fori_loop(0, detected.shape[0], one, (d, pending, jnp.int32(0), hits))


def physics_event_map(comps, command_id, channels, partners) -> EventMap:
    """The model's events ↔ a scene's physics, by name: ``command_id(name)`` the physics command of an event (0:
    none), ``channels`` the detection channels in order, ``partners`` (int[K]) the channel undoing each."""
    import numpy as np

    names = list(comps.events)
    command = np.array([command_id(e) for e in names], np.int32)
    event = np.array([names.index(c) if c in names else -1 for c in channels], np.int32)
    return EventMap(command=jnp.asarray(command), event=jnp.asarray(event), partner=jnp.asarray(partners))


def mjcf_system(xml: str):
    """The Brax ``System`` (MJX backend) of an MJCF model, MuJoCo's warnings and mujoco.mjx's warp notice kept
    off the streams (:mod:`jaxsim._quiet`)."""
    import warnings

    from brax.io import mjcf

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return mjcf.loads(xml)


class ScenarioModel:
    """What a scenario environment carries beside its physics: its DES model ``problem`` (a
    :class:`symsup.Problem`), the DES ``components`` and the supervisor's ``synthesis`` summary; its compiled
    programs are made from everything else (:meth:`fingerprint_fields`)."""

    problem: Any
    components: Any
    synthesis: dict[str, Any]

    def attach(self, problem, comps, synthesis: dict[str, Any]) -> None:
        self.problem, self.components, self.synthesis = problem, comps, synthesis

    def fingerprint_fields(self) -> dict[str, Any]:
        """What the env's compiled programs are made from (:func:`jaxsim.cache.fingerprint`): its fields less the
        DES model and the synthesis summary (its times differ in every run), which no program reads."""
        return {k: v for k, v in vars(self).items() if k not in ("problem", "synthesis")}


def synthesized(scenario: str, problem, method: str, cache: str | None):
    """supC of ``problem`` by ``method``, compiled to the DES components, lookup tables (numpy leaves) and summary;
    kept in the user cache (:func:`jaxsim.cache.cached`, keyed by the scenario, the model's CIF text, the engine and
    a digest of the sources of symsup and jaxsim.des; ``cache``: the folder, None the default, "" none)."""
    import symsup
    from jaxsim.cache import cached, source_digest
    from symsup.cif.problem import problem_cif

    key = f"{scenario}|{source_digest('symsup', 'jaxsim.des')}|{method}|{problem_cif(problem)}"
    return cached("supervisors", key, lambda: compile_tables(symsup.synthesize(problem, method=method)), cache)


def compile_tables(sup) -> tuple[Any, DESTables, dict[str, Any]]:
    """The supervisor's DES components, lookup tables (numpy leaves) and summary."""
    import numpy as np

    from jaxsim.des.compile import compile_supervisor
    from jaxsim.des.components import des_components

    comps = des_components(sup.model, sup)
    tables = jax.tree_util.tree_map(np.asarray, compile_supervisor(sup, components=comps))
    return comps, tables, sup.summary()


SPEC_METRIC = "violations:"
"""Metric ``violations:NAME``: this step's violations of specification NAME."""
AFTER_METRIC = "failed_after:"
"""Metric ``failed_after:NAME``: this step's failures within ``failure_window`` steps of a violation of NAME."""
NEVER = 1 << 30
"""Steps since a violation that never happened."""


@dataclasses.dataclass(frozen=True)
class Outcome:
    """Per environment of a rollout (numpy, from :class:`jaxsim.rollout.Totals`), what every scenario reports: task
    reached, violations, model mismatches, detections, resynchronised detections (dropped echoes of refused ones),
    blocked (ever: nothing the loop allows where the DES is not marked), steps until done (reached and marked; −1:
    never), commands issued and how many followed the supervisor's paths (``guided``), and per specification and
    failure kind (:attr:`KINDS`) the counts (name → int[n]); ``failed_after``: the failures that followed a
    violation of the specification within the env's ``failure_window`` steps. Scenarios subclass it with their
    failure kinds and extra maxima."""

    reached: Any
    violations: Any
    mismatches: Any
    detections: Any
    resynced: Any
    blocked: Any
    steps: Any
    commands: Any
    guided: Any
    spec_violations: dict[str, Any]
    failures: dict[str, Any]
    failed_after: dict[str, Any]

    KINDS: ClassVar[tuple[str, ...]] = ()
    SPEC_METRIC: ClassVar[str] = SPEC_METRIC
    AFTER_METRIC: ClassVar[str] = AFTER_METRIC

    @property
    def failed(self):
        """bool[n]: the environments with at least one physical failure."""
        return sum(self.failures.values()) > 0

    @classmethod
    def common(cls, totals, n: int | None = None) -> dict[str, Any]:
        """The base fields of the first ``n`` environments (all: None) of a rollout's totals, and the totals."""
        import numpy as np

        t = jax.tree_util.tree_map(lambda a: np.asarray(a)[:n], totals)
        count = lambda k: t.sums[k].astype(np.int64)  # noqa: E731
        spec, after = cls.SPEC_METRIC, cls.AFTER_METRIC
        return dict(reached=t.maxes["reached"] > 0, violations=count("violations"), mismatches=count("mismatches"),
                    detections=count("detections"), resynced=count("resynchronised"), blocked=t.maxes["blocked"] > 0,
                    steps=t.firsts["completed"], commands=count("commanded"), guided=count("guided"),
                    spec_violations={k[len(spec):]: count(k) for k in t.sums if k.startswith(spec)},
                    failures={k: count(k) for k in cls.KINDS},
                    failed_after={k[len(after):]: count(k) for k in t.sums if k.startswith(after)}), t


class PhysicsEventEnv(EventEnv):
    """An :class:`EventEnv` over a physics simulation ``sim`` (a Brax ``PipelineEnv``, whose ``sys``, ``backend``
    and ``dt`` it exposes: Brax's domain randomisation swaps ``sys`` in and out) and the DES ``components``
    matched to it by ``events`` (:class:`EventMap`): :meth:`index_model` sets the action events (the
    controllable events with a physics command), the names, the specifications and the one-hot layout of q."""

    sim: Any
    events: EventMap
    failure_window: int

    def bind(self, sim, params, comps, tables: DESTables, failure_window: int, command_id, partners) -> None:
        """Set the physics ``sim`` (its detection ``channels``), its ``params``, the default ``tables``, the events'
        map to the physics (:func:`physics_event_map` of ``command_id(name)`` and ``partners``), the failure window
        and the model's index (:meth:`index_model`)."""
        self.sim, self.params, self.tables = sim, params, tables
        self.channels = sim.channels
        self.events = physics_event_map(comps, command_id, sim.channels, partners)
        self.failure_window = int(failure_window)
        self.index_model(comps)

    def index_model(self, comps) -> None:
        import numpy as np

        ctrl = np.asarray(comps.controllable) & (np.asarray(self.events.command) > 0)
        self.action_events = jnp.asarray(np.flatnonzero(ctrl), jnp.int32)
        self.idle = True
        self.event_names = tuple(comps.events)
        self.component_names = tuple(comps.names)
        self._specs = tuple(int(c) for c in np.flatnonzero(~np.asarray(comps.plant)))
        self.sizes = np.asarray(comps.sizes, np.int64)
        self._offsets = jnp.asarray(np.concatenate([[0], np.cumsum(self.sizes)[:-1]]), jnp.int32)

    def one_hot(self, q: jax.Array) -> jax.Array:
        """float32[Σ sizes]: q_c one-hot per DES component, concatenated."""
        return jnp.zeros(int(self.sizes.sum()), jnp.float32).at[self._offsets + q].set(1.0)

    def fire(self, tables: DESTables, d: runtime.DESState, event: jax.Array
             ) -> tuple[runtime.DESState, jax.Array, jax.Array]:
        """Fire controllable ``event`` (−1: none) in the DES: (the new DES state, whether the plant accepted it, the
        physics command to run: the event's where accepted, else 0)."""
        d1 = runtime.apply(tables, d, event)
        accepted = (event >= 0) & (d1.mismatches == d.mismatches)
        return d1, accepted, self.events.command[jnp.maximum(event, 0)] * accepted

    def spec_names(self) -> tuple[str, ...]:
        """The specifications' component names, in the order of the ``since`` counters."""
        return tuple(self.component_names[c] for c in self._specs)

    def spec_metric_zeros(self) -> dict[str, jax.Array]:
        """The per-specification metrics (``violations:NAME``, ``failed_after:NAME``), zero."""
        z = jnp.zeros(())
        return {prefix + n: z for prefix in (SPEC_METRIC, AFTER_METRIC) for n in self.spec_names()}

    def never_since(self) -> jax.Array:
        """int32[#specs]: the ``since`` counters of a fresh episode (no violation yet: :data:`NEVER`)."""
        return jnp.full(len(self._specs), NEVER, jnp.int32)

    def spec_metrics(self, per_spec: jax.Array, since: jax.Array, failed: jax.Array
                     ) -> tuple[dict[str, jax.Array], jax.Array]:
        """This step's per-specification metrics and the new ``since`` counters: ``per_spec`` (int32[C], the
        violations of each component this step), ``since`` (steps since each specification's last violation),
        ``failed`` (this step's failures). A failure counts after NAME when NAME was violated within
        ``failure_window`` steps (this one included)."""
        since = jnp.where(per_spec[jnp.asarray(self._specs, jnp.int32)] > 0, 0, jnp.minimum(since + 1, NEVER))
        after = failed * (since <= self.failure_window)
        names = self.spec_names()
        metrics = {SPEC_METRIC + n: per_spec[c] for n, c in zip(names, self._specs)}
        metrics.update({AFTER_METRIC + n: after[j] for j, n in enumerate(names)})
        return metrics, since

    @property
    def sys(self):
        """The MJX ``System`` (settable: Brax's domain randomisation swaps it in and out)."""
        return self.sim.sys

    @sys.setter
    def sys(self, value) -> None:
        self.sim.sys = value

    @property
    def backend(self) -> str:
        return self.sim.backend

    @property
    def dt(self):
        return self.sim.dt
