"""Published figures: Wonham's textbook supervisors."""
import pytest

from symsup.examples.textbook import dining_philosophers, small_factory, transfer_line
from symsup.explicit import synthesize


def test_small_factory_buffer_one_with_repair_priority():
    sup = synthesize(small_factory(1))
    assert (sup.controlled_states, sup.controlled_transitions) == (12, 24)


def test_transfer_line():
    sup = synthesize(transfer_line(3, 1))
    assert (sup.controlled_states, sup.controlled_transitions) == (28, 65)


@pytest.mark.parametrize("n", range(2, 7))
def test_dining_philosophers(n):
    sup = synthesize(dining_philosophers(n))
    assert sup.controlled_states == 3 ** n - 2
