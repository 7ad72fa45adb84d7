"""symsup: supervisory control synthesis (Ramadge–Wonham) with an explicit and a BDD-based symbolic engine."""
from symsup.errors import BudgetExceeded, InputError, SymsupError
from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem
from symsup.supervisor import ExplicitSupervisor, Supervisor

__all__ = ["Automaton", "Event", "Problem", "Supervisor", "ExplicitSupervisor", "InputError",
           "BudgetExceeded", "SymsupError"]
__version__ = "0.1.0"
