"""Corners of ESCET's synthesis semantics, on every engine, with counts worked out by hand."""
from __future__ import annotations

from symsup.cif import load

# u at x = 1 would lead to x = 2, which the plant invariant forbids: that move does not exist in the plant, so
# the requirement's blocking u there is no violation. X = {x = 0, x = 1} (2 states). Were the move taken to
# exist, x = 1 would be bad, and x = 0 with it (u is uncontrollable): an empty supervisor.
PLANT_INVARIANT_ON_TARGET = """
plant automaton p:
  uncontrollable u;
  controllable c;
  disc int[0..2] x = 0;
  location l0:
    initial; marked;
    edge u do x := x + 1;
    edge c do x := 0;
end
plant invariant p.x <= 1;
requirement automaton r:
  location:
    initial; marked;
    edge p.u when p.x = 0;
end
"""


def test_move_into_a_plant_invariant_violation_does_not_exist(engine, tmp_path):
    path = tmp_path / "invariant.cif"
    path.write_text(PLANT_INVARIANT_ON_TARGET)
    sup = engine.synthesize(load(path))
    assert (sup.controlled_states, sup.controlled_transitions) == (2, 3)  # 0 -u-> 1, 0 -c-> 0, 1 -c-> 0
