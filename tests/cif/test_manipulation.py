"""The bundled CIF manipulation model and the automata version of symsup.examples give the same supervisor."""
from __future__ import annotations

from importlib.resources import files

from symsup import synthesize
from symsup.cif import load
from symsup.examples.manipulation import manipulation_problem
from symsup.explicit.synthesis import synthesize as synthesize_automata


def test_manipulation4_matches_automata_model() -> None:
    model = load(files("symsup.examples") / "data" / "manipulation4.cif")
    reference = synthesize_automata(manipulation_problem(4))
    sym = synthesize(model, method="symbolic")
    assert sym.controlled_states == reference.controlled_states > 0
    assert sym.controlled_transitions == reference.controlled_transitions
