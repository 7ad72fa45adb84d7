"""``symsup.synthesize``: supC(E, G) by one engine (:func:`symsup.synthesis.synthesize`: ``symbolic``,
``explicit``) or composed of local supervisors (``modular``, ``multilevel``: :mod:`symsup.modular`, whose local
syntheses use the engines). The composite methods live here, above both, so that the engines never import the
modules that compose them.
"""
from __future__ import annotations

from typing import Any

from symsup.errors import InputError
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor
from symsup.synthesis import METHODS, Model, check_choice, validate_options
from symsup.synthesis import synthesize as synthesize_engine

COMPOSITE = ("modular", "multilevel")
"""Methods that compose local supervisors, each synthesized by one of :data:`symsup.synthesis.METHODS`."""


def synthesize(model: Model, *, method: str = "symbolic", **options: Any) -> Supervisor:
    """supC(E, G) of ``model``: by the ``symbolic`` or ``explicit`` engine (:func:`symsup.synthesis.synthesize`,
    its options), or, for a :class:`~symsup.model.problem.Problem`, ``modular`` / ``multilevel``: local
    supervisors and their nonconflict check (:func:`symsup.modular.synthesize_modular`,
    :func:`symsup.modular.multilevel.synthesize_multilevel`) with ``engine`` (the local engine, default
    symbolic), ``scheduler``, ``workers``, ``parallel``, ``groups`` (modular) and the engine's options."""
    if method not in COMPOSITE:
        check_choice("method", method, METHODS + COMPOSITE)
        return synthesize_engine(model, method=method, **options)
    engine = options.pop("engine", "symbolic")
    check_choice("engine", engine, METHODS)
    keys = ("scheduler", "workers", "parallel") + (("groups",) if method == "modular" else ())
    composite = {k: options.pop(k) for k in keys if k in options}
    validate_options(engine, options)
    if not isinstance(model, Problem):
        raise InputError(f"{method} synthesis takes a Problem (plants and specifications), not a "
                         f"{type(model).__name__}")
    if method == "modular":
        from symsup.modular import synthesize_modular
        return synthesize_modular(model, method=engine, **composite, **options)
    from symsup.modular.multilevel import synthesize_multilevel
    return synthesize_multilevel(model, method=engine, **composite, **options)
