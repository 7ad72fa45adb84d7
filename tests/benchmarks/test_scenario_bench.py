"""benchmarks/scenario.py's sizes part: the record of each scenario's model for the first sizes, both engines
agreeing, the size key named by the scenario's option, the command recorded."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import scenario  # noqa: E402


@pytest.mark.parametrize("name, key", [("fixture", "clamps"), ("part_feeder", "fences"), ("transport", "robots")])
def test_sizes_record_both_engines_per_size(tmp_path, monkeypatch, name, key):
    out = tmp_path / "s.json"
    argv = ["--part", "sizes", "--max-size", "2", "--explicit-up-to", "2", "--devices", "1", "--out", str(out)]
    monkeypatch.setattr(sys, "argv", [f"benchmarks/{name}.py", *argv])
    scenario.main(name, argv)
    data = json.loads(out.read_text())
    assert data["command"].startswith(f"python benchmarks/{name}.py --part sizes") and data["rollouts"] == []
    assert [r[key] for r in data["sizes"]] == [1, 2]
    for r in data["sizes"]:
        assert r["symbolic"]["status"] == r["explicit"]["status"] == "ok"
        assert r["symbolic"]["controlled_states"] == r["explicit"]["controlled_states"] > 0
    assert data["sizes"][0]["components"] < data["sizes"][1]["components"]
