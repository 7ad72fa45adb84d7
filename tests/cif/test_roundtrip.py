"""The written controlled system parses again and re-synthesizes to the same counts (the guards themselves are
checked by test_writer.py, which takes the requirements out)."""
from __future__ import annotations

from pathlib import Path

import pytest

from symsup import synthesize
from symsup.cif import load, write_controlled


@pytest.mark.parametrize("method", ["symbolic", "explicit"])
def test_round_trip_datasynth(method: str, tmp_path: Path, datasynth) -> None:
    tests, rows = datasynth
    for name, _ in rows:
        model = load(tests / name)
        sup = synthesize(model, method=method)
        out = tmp_path / f"{method}_{name}"
        write_controlled(model, sup, out)
        again = synthesize(load(out))
        assert again.controlled_states == sup.controlled_states, name
        assert again.controlled_transitions == sup.controlled_transitions, name


def test_round_trip_with_imports(tmp_path: Path, benchmarks) -> None:
    src = benchmarks / "festo" / "station6.cif"
    model = load(src)
    sup = synthesize(model)
    out = tmp_path / "sub" / "controlled.cif"
    out.parent.mkdir()
    write_controlled(model, sup, out)
    assert synthesize(load(out)).controlled_states == sup.controlled_states
    assert not list(out.parent.glob("*.tmp"))
