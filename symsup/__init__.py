"""symsup: supervisory control synthesis (Ramadge–Wonham) with an explicit and a BDD-based symbolic engine.

``symsup.synthesize(model, method="symbolic" | "explicit", **engine_options)`` takes a :class:`Problem`, an
:class:`Efa` or the path of a CIF model and returns a :class:`Supervisor` (see ``docs/architecture.md``).
"""
from importlib import metadata as _metadata

from symsup.errors import BudgetExceeded, InputError, SymsupError
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import Efa
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor
from symsup.api import synthesize
from symsup.synthesis import METHODS

__all__ = ["Automaton", "Event", "Problem", "Efa", "Supervisor", "ExplicitSupervisor", "SymbolicSupervisor",
           "synthesize", "reduce", "METHODS", "InputError", "BudgetExceeded", "SymsupError"]


def __getattr__(name: str):
    """The engines' supervisor classes and ``reduce``, imported on first use (the engines load their BDD or numpy
    code)."""
    if name == "ExplicitSupervisor":
        from symsup.explicit.supervisor import ExplicitSupervisor
        return ExplicitSupervisor
    if name == "reduce":  # supervisor reduction (symsup.reduction)
        from symsup.reduction import reduce
        return reduce
    if name == "SymbolicSupervisor":
        from symsup.symbolic.supervisor import SymbolicSupervisor
        return SymbolicSupervisor
    raise AttributeError(f"module 'symsup' has no attribute {name!r}")
try:  # the installed distribution's version (pyproject.toml), not a second copy of it
    __version__: str = _metadata.version("symsup")
except _metadata.PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"
