"""ESCET's datasynth test models under every static variable order: the counts of expected.tsv must not depend on
the order (the default order, and every engine, are covered by ``tests/engines/test_escet.py``)."""
from __future__ import annotations

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.errors import InputError
from symsup.symbolic.ordering import DEFAULT_ORDER, ORDERS

FAST_ORDER = "model"
OTHER_ORDERS = [FAST_ORDER] + [pytest.param(o, marks=pytest.mark.slow) for o in ORDERS
                               if o not in (DEFAULT_ORDER, FAST_ORDER)]


@pytest.mark.parametrize("order", OTHER_ORDERS)
def test_datasynth_models_under_order(order: str, datasynth) -> None:
    tests, rows = datasynth
    mismatches, matched = [], 0
    for name, count in rows:
        try:
            model = load(tests / name)
        except InputError:
            continue  # rejections are checked (with their message) by tests/engines/test_escet.py
        got = synthesize(model, order=order).controlled_states
        if got == count:
            matched += 1
        else:
            mismatches.append(f"{name}: {got} != {count}")
    assert not mismatches, mismatches
    assert matched >= 100
