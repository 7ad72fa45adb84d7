"""ESCET's expected results, on every engine: each datasynth test model's controlled-system state count
(expected.tsv, forward reachability on). Every row must match, except the models named in tests/conftest.py's
DATASYNTH_REJECTED, which must be rejected cleanly ('unsupported: <construct>' with file and line)."""
from __future__ import annotations

import pytest

from symsup.cif import load
from symsup.errors import InputError


def test_datasynth_expected_counts(engine, datasynth, datasynth_rejected, capsys):
    tests, rows = datasynth
    for name, (construct, _reason) in datasynth_rejected.items():
        with pytest.raises(InputError) as info:
            load(tests / name)
        assert info.value.message.startswith(f"unsupported: {construct}") and info.value.file, name
    tally = {"matched": 0}
    mismatches = []
    for name, count in rows:
        model = load(tests / name)  # an unexpected rejection fails here
        got = engine.synthesize(model).controlled_states
        if got == count:
            tally["matched"] += 1
        else:
            mismatches.append(f"{name}: {got} != {count}")
    with capsys.disabled():
        print(f"\ndatasynth-tests ({engine.name}): " + ", ".join(f"{k} {v}" for k, v in tally.items()))
    assert not mismatches, mismatches
    assert tally["matched"] == len(rows) == 108 - len(datasynth_rejected), tally
