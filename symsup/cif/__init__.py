"""CIF models (extended finite automata, Eclipse ESCET): the front end that compiles into the EFA.

``load(path)`` parses (lark, from ESCET's grammar), resolves and type-checks a model into a :class:`CifModel`
whose ``efa`` both engines take (``symsup.synthesize(model)``, ESCET data-based synthesis semantics);
``write_controlled(model, supervisor, path)`` writes the controlled system as CIF.
"""
from symsup.cif.model import CifModel, load
from symsup.cif.writer import write_controlled

__all__ = ["CifModel", "load", "write_controlled"]
