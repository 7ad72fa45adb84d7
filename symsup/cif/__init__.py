"""CIF models (extended finite automata, Eclipse ESCET): load, synthesize, write the controlled system.

``load(path)`` parses (lark, from ESCET's grammar), resolves and type-checks a model into a :class:`CifModel`;
``synthesize(model, method=...)`` computes its supervisor with ESCET data-based synthesis semantics;
``write_controlled(model, supervisor, path)`` writes the controlled system as CIF.
"""
from symsup.cif.model import CifModel, load
from symsup.cif.supervisor import CifSupervisor
from symsup.cif.synthesis import synthesize
from symsup.cif.writer import write_controlled

__all__ = ["CifModel", "CifSupervisor", "load", "synthesize", "write_controlled"]
