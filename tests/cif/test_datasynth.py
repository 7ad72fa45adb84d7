"""ESCET's datasynth test models under every static variable order and both strategies: the counts of
expected.tsv must not depend on them (the default order and strategy, on every engine, are covered by
``tests/engines/test_escet.py``)."""
from __future__ import annotations

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.symbolic.fixpoints import DEFAULT_STRATEGY, STRATEGIES
from symsup.symbolic.ordering import DEFAULT_ORDER, ORDERS

CONFIGS = [(o, s) for o in ORDERS for s in STRATEGIES if (o, s) != (DEFAULT_ORDER, DEFAULT_STRATEGY)]


@pytest.mark.parametrize("order, strategy", CONFIGS)
def test_datasynth_models_under_order(order: str, strategy: str, datasynth) -> None:
    tests, rows = datasynth
    mismatches, matched = [], 0
    for name, count in rows:
        model = load(tests / name)  # every row loads (tests/engines/test_escet.py: REJECTED is empty)
        got = synthesize(model, order=order, strategy=strategy).controlled_states
        if got == count:
            matched += 1
        else:
            mismatches.append(f"{name}: {got} != {count}")
    assert not mismatches, mismatches
    assert matched == len(rows)
