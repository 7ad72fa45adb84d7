"""Every ESCET datasynth test model matches expected.tsv exactly or is rejected as unsupported, with the
explicit engine and with the symbolic engine under the default and the model variable order (the other orders
under the slow mark): counts must not depend on the order."""
from __future__ import annotations

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.symbolic.ordering import DEFAULT_ORDER, ORDERS
from symsup.errors import InputError

SECOND_ORDER = "model"
CONFIGS = [("symbolic", DEFAULT_ORDER), ("symbolic", SECOND_ORDER), ("explicit", DEFAULT_ORDER)] + [
    pytest.param("symbolic", o, marks=pytest.mark.slow) for o in ORDERS if o not in (DEFAULT_ORDER, SECOND_ORDER)]


@pytest.mark.parametrize(("method", "order"), CONFIGS)
def test_datasynth_models(method: str, order: str, datasynth, capsys: pytest.CaptureFixture) -> None:
    tests, rows = datasynth
    tally = {"matched": 0, "unsupported": 0, "mismatched": 0}
    mismatches = []
    for name, count in rows:
        try:
            model = load(tests / name)
        except InputError as exc:
            assert "unsupported" in exc.message, f"{name}: rejected without 'unsupported': {exc}"
            tally["unsupported"] += 1
            continue
        options = {"order": order} if method == "symbolic" else {}
        got = synthesize(model, method=method, **options).controlled_states
        if got == count:
            tally["matched"] += 1
        else:
            tally["mismatched"] += 1
            mismatches.append(f"{name}: {got} != {count}")
    with capsys.disabled():
        label = f"{method}, order {order}" if method == "symbolic" else method
        print(f"\ndatasynth-tests ({label}): " + ", ".join(f"{k} {v}" for k, v in tally.items()))
    assert not mismatches, mismatches
    assert tally["matched"] > 0


def test_backends_agree(datasynth) -> None:
    tests, rows = datasynth
    for name, count in rows[:40]:
        try:
            model = load(tests / name)
        except InputError:
            continue
        assert synthesize(model, backend="autoref").controlled_states == count, name
