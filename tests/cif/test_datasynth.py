"""Every ESCET datasynth test model matches expected.tsv exactly or is rejected as unsupported."""
from __future__ import annotations

import pytest

from symsup.cif import load, synthesize
from symsup.errors import InputError


@pytest.mark.parametrize("method", ["symbolic", "explicit"])
def test_datasynth_models(method: str, datasynth, capsys: pytest.CaptureFixture) -> None:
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
        got = synthesize(model, method=method).controlled_states
        if got == count:
            tally["matched"] += 1
        else:
            tally["mismatched"] += 1
            mismatches.append(f"{name}: {got} != {count}")
    with capsys.disabled():
        print(f"\ndatasynth-tests ({method}): " + ", ".join(f"{k} {v}" for k, v in tally.items()))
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
