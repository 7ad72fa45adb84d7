"""Explicit engine: on-the-fly synchronous product and supC by linear-time fixpoint passes."""
from symsup.explicit.analysis import (accessible, coaccessible, is_controllable, is_nonblocking, trim)
from symsup.explicit.language import equivalent
from symsup.explicit.product import synchronous_product
from symsup.explicit.synthesis import plant_states, synthesize

__all__ = ["synthesize", "plant_states", "synchronous_product", "accessible", "coaccessible", "trim",
           "is_controllable", "is_nonblocking", "equivalent"]
