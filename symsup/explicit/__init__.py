"""Explicit engine: the reachable state space of an EFA (a plain-automata problem or a CIF model), enumerated
breadth first and vectorised with numpy, and supC by linear-time fixpoint passes on it."""
from symsup.explicit.analysis import (accessible, coaccessible, is_controllable, is_nonblocking, trim)
from symsup.explicit.language import equivalent
from symsup.explicit.product import synchronous_product
from symsup.explicit.supervisor import ExplicitSupervisor
from symsup.explicit.synthesis import plant_states, synthesize

__all__ = ["synthesize", "plant_states", "ExplicitSupervisor", "synchronous_product", "accessible",
           "coaccessible", "trim", "is_controllable", "is_nonblocking", "equivalent"]
