"""The scenario registry: ``jaxsim.make(name, **params)``, as Brax's ``envs.get_environment`` and MuJoCo
Playground's ``registry.load``.

A scenario is an event-driven Brax environment (:class:`jaxsim.scenarios.base.EventEnv`) that carries its
discrete-event model and everything the closed loop needs:

* ``problem`` — the plants and specifications for its parameters (a :class:`symsup.Problem`); ``cif()`` the
  same model as CIF text;
* ``components``, ``tables`` and ``synthesis`` (the supervisor's summary) — supC(E, G) synthesized on first use
  and cached in the user cache (:mod:`jaxsim.cache`), compiled to lookup tables;
* its detectors (physics → uncontrollable events) and controllers (controllable events → actuator targets) in
  ``step_event``; its task reward, success and metrics in the step's ``reward`` and ``metrics``;
* ``policy(epsilon, rate)`` — its scripted task policy, ``trace`` — what a drawing of a rollout needs.

Wrap it with :class:`jaxsim.shield.SupervisorWrapper` (``env.tables``) and roll it out with
:func:`jaxsim.rollout.run`.
"""
from __future__ import annotations

from typing import Any
from collections.abc import Callable

_FACTORIES: dict[str, tuple[str, str]] = {
    "fingers": ("jaxsim.manipulation.scenario", "fingers"),
    "fixture": ("jaxsim.fixture.scenario", "fixture"),
    "part_feeder": ("jaxsim.part_feeder.scenario", "part_feeder"),
    "transport": ("jaxsim.transport.scenario", "transport"),
}
_REGISTERED: dict[str, Callable[..., Any]] = {}


def register(name: str, factory: Callable[..., Any]) -> None:
    """Register ``factory(**params)`` as scenario ``name``."""
    _REGISTERED[name] = factory


def names() -> tuple[str, ...]:
    """The registered scenarios."""
    return tuple(sorted(set(_FACTORIES) | set(_REGISTERED)))


def make(name: str, **params: Any):
    """The environment of scenario ``name`` for ``params`` (module docstring)."""
    if name in _REGISTERED:
        return _REGISTERED[name](**params)
    if name not in _FACTORIES:
        raise ValueError(f"unknown scenario {name!r} (scenarios: {', '.join(names())})")
    import importlib

    module, attr = _FACTORIES[name]
    return getattr(importlib.import_module(module), attr)(**params)
