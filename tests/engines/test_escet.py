"""ESCET's expected results, on every engine: each datasynth test model's controlled-system state count
(expected.tsv, forward reachability on), or a clean 'unsupported' rejection with file and line."""
from __future__ import annotations

from symsup.cif import load
from symsup.errors import InputError


def test_datasynth_expected_counts(engine, datasynth, capsys):
    tests, rows = datasynth
    tally = {"matched": 0, "unsupported": 0}
    mismatches = []
    for name, count in rows:
        try:
            model = load(tests / name)
        except InputError as exc:
            assert exc.message.startswith("unsupported: ") and exc.file, f"{name}: rejected badly: {exc}"
            tally["unsupported"] += 1
            continue
        got = engine.synthesize(model).controlled_states
        if got == count:
            tally["matched"] += 1
        else:
            mismatches.append(f"{name}: {got} != {count}")
    with capsys.disabled():
        print(f"\ndatasynth-tests ({engine.name}): " + ", ".join(f"{k} {v}" for k, v in tally.items()))
    assert not mismatches, mismatches
    assert tally["matched"] >= 100, tally  # 108 of the shared models are supported today
