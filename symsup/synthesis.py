"""The one entry point: ``synthesize(model, method=..., **engine_options)``, options validated in one place.

``model`` is a :class:`~symsup.model.problem.Problem` (plain automata), an :class:`~symsup.model.efa.Efa`, a
loaded :class:`~symsup.cif.model.CifModel` or the path of a CIF file; every form reaches the engines as an
EFA.  Bad option values raise :class:`~symsup.errors.InputError` (exit status 2 on the command line).
"""
from __future__ import annotations

import math
import numbers
import time
from pathlib import Path
from typing import Any
from collections.abc import Callable

from symsup.errors import InputError
from symsup.model.efa import Efa
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor

METHODS = ("symbolic", "explicit")
Model = Any  # Problem | Efa | CifModel | str | Path


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise InputError(f"{name}: {value!r} is not one of {', '.join(choices)}")


def _positive(name: str, value: Any, integral: bool) -> None:
    numeric = isinstance(value, numbers.Integral if integral else numbers.Real)
    if value is not None and (isinstance(value, bool) or not numeric or not value > 0
                              or not math.isfinite(value)):
        raise InputError(f"{name}: expected a positive {'integer' if integral else 'finite number'}, "
                         f"got {value!r}")


def validate_options(method: str, options: dict[str, Any]) -> None:
    from symsup.symbolic import BACKENDS, FIXPOINT_ORDERS, ORDERS, STRATEGIES
    checks: dict[str, Callable[[Any], None]] = {
        "time_limit": lambda v: _positive("time_limit", v, False),
        "progress": lambda v: None if v is None or callable(v) else _raise("progress: expected a callable"),
    }
    if method == "symbolic":
        checks.update({
            "backend": lambda v: check_choice("backend", v, tuple(BACKENDS)),
            "order": lambda v: check_choice("order", v, ORDERS),
            "strategy": lambda v: check_choice("strategy", v, STRATEGIES),
            "fixpoint_order": lambda v: check_choice("fixpoint_order", v, FIXPOINT_ORDERS),
            "reorder": lambda v: None if isinstance(v, bool) else _raise("reorder: expected True or False"),
            "max_nodes": lambda v: _positive("max_nodes", v, True),
        })
    else:
        checks["max_states"] = lambda v: _positive("max_states", v, True)
    for key, value in options.items():
        if key not in checks:
            raise InputError(f"unknown option {key!r} for the {method} engine "
                             f"(options: {', '.join(sorted(checks))})")
        checks[key](value)


def _raise(message: str) -> None:
    raise InputError(message)


def as_model(model: Model) -> Problem | Efa:
    """A problem or EFA as it is; a CIF model or path compiled to its EFA."""
    if isinstance(model, (Problem, Efa)):
        return model
    if isinstance(model, (str, Path)):
        from symsup.cif import load
        model = load(model)
    efa = getattr(model, "efa", None)
    if not isinstance(efa, Efa):
        raise InputError(f"cannot synthesize a {type(model).__name__}: give a Problem, an Efa or a CIF model")
    return efa


def synthesize(model: Model, *, method: str = "symbolic", **options: Any) -> Supervisor:
    """supC(E, G) of ``model`` by the ``symbolic`` (BDD) or ``explicit`` engine; ``stats["seconds"]`` is the
    wall time of the call.  Symbolic options: ``backend``, ``order``, ``strategy``, ``fixpoint_order``,
    ``reorder``, ``max_nodes``, ``time_limit``, ``progress``; explicit: ``max_states``, ``time_limit``,
    ``progress`` (see :func:`symsup.symbolic.synthesize`, :func:`symsup.explicit.synthesize`). The composite
    methods (modular, multilevel) are :func:`symsup.api.synthesize`'s."""
    check_choice("method", method, METHODS)
    validate_options(method, options)
    t0 = time.perf_counter()
    m = as_model(model)
    engine: Callable[..., Supervisor]
    if method == "symbolic":
        from symsup.symbolic import synthesize as engine
    else:
        from symsup.explicit import synthesize as engine
    sup = engine(m, **options)
    sup.stats["seconds"] = time.perf_counter() - t0
    return sup


def plant_states(model: Model, *, method: str = "symbolic", **options: Any) -> int:
    """Reachable states of the plant G alone, by the chosen engine (options as for :func:`synthesize`;
    synthesis-only ones are ignored)."""
    check_choice("method", method, METHODS)
    validate_options(method, options)
    m = as_model(model)
    count: Callable[..., int]
    if method == "symbolic":
        from symsup.symbolic import plant_states as count
        return int(count(m, **options))
    from symsup.explicit import plant_states as count
    return int(count(m, **{k: v for k, v in options.items() if k in ("max_states", "time_limit", "progress")}))
