"""``symsup synth MODEL.cif`` with ESCET cifdatasynth's option names (docs/cif.md): the mapping of the
fixed-point order and forward reachability, the default output path, the supervisor name and namespace,
the statistics, and clean errors for bad values."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from symsup.cif import load
from symsup.cli import main
from symsup.escet import escet_fixpoint_order

MODELS = Path(__file__).with_name("models")


def run(capsys, *argv: str) -> tuple[int, dict | None, str]:
    code = main(["synth", *argv, "-q"])
    out, err = capsys.readouterr()
    return code, (json.loads(out.strip().splitlines()[-1]) if code == 0 and "--json" in argv else None), err


@pytest.fixture
def model(tmp_path: Path) -> Path:
    dst = tmp_path / "alg_locations.cif"
    shutil.copy(MODELS / "alg_locations.cif", dst)
    return dst


@pytest.mark.parametrize("escet, reach, ours, want", [
    (None, None, "reach-ctrl-nb-reach", "reach-ctrl-nb-reach"),
    (None, "on", "ctrl-nb", "ctrl-nb-reach"),
    (None, "off", "reach-ctrl-nb-reach", "ctrl-nb"),
    (None, "off", "nb-ctrl-reach", "nb-ctrl"),
    ("nonblock-ctrl-reach", None, "reach-ctrl-nb-reach", "nb-ctrl"),  # ESCET: forward reachability off
    ("nonblock-ctrl-reach", "on", "reach-ctrl-nb-reach", "nb-ctrl-reach"),
    ("ctrl-reach-nonblock", "on", "reach-ctrl-nb-reach", "ctrl-nb-reach"),
    ("reach-ctrl-nonblock", "on", "reach-ctrl-nb-reach", "reach-ctrl-nb-reach"),
    ("reach-nonblock-ctrl", "on", "reach-ctrl-nb-reach", "reach-nb-ctrl-reach"),
    ("reach-nonblock-ctrl", "off", "reach-ctrl-nb-reach", "nb-ctrl"),
])
def test_fixed_point_order_mapping(escet, reach, ours, want):
    assert escet_fixpoint_order(escet, reach, ours) == want


def test_forward_reach_changes_the_count(capsys, model):
    """Without forward reachability ESCET counts every controllable nonblocking state, reachable or not: 15
    here (each location with n = 0..4; every one reaches off with c_off), with it the 10 reachable ones."""
    code, on, _ = run(capsys, str(model), "--json", "--forward-reach", "on")
    assert code == 0 and on["controlled_states"] == 10 and on["fixpoint_order"] == "reach-ctrl-nb-reach"
    code, off, _ = run(capsys, str(model), "--json", "--forward-reach", "off")
    assert code == 0 and off["fixpoint_order"] == "ctrl-nb" and off["controlled_states"] == 15
    code, esc, _ = run(capsys, str(model), "--json", "--fixed-point-order", "nonblock-ctrl-reach")
    assert esc["controlled_states"] == 15 and esc["escet"] == {"fixed_point_order": "nonblock-ctrl-reach"}
    code, exp, _ = run(capsys, str(model), "--json", "--method", "explicit", "--forward-reach", "on",
                       "--exploration-strategy", "chaining-fixed")
    assert exp["controlled_states"] == 10


def test_exploration_strategy_maps_to_ours(capsys, model):
    code, out, _ = run(capsys, str(model), "--json", "--exploration-strategy", "chaining-workset")
    assert code == 0 and out["strategy"] == "chaining" and out["controlled_states"] == 10


def test_default_output_path_and_supervisor_name(capsys, model):
    code, out, _ = run(capsys, str(model), "--json", "-o")
    written = model.with_name("alg_locations.ctrlsys.cif")
    assert code == 0 and out["output"] == str(written) and out["supervisor_name"] == "sup"
    assert "supervisor automaton sup:" in written.read_text()
    written.unlink()
    code, out, _ = run(capsys, str(model), "--json", "--sup-name", "ctrl")  # a name asks for the output
    assert code == 0 and "supervisor automaton ctrl:" in written.read_text()
    assert load(written).efa.automata[-1].name == "ctrl"


def test_supervisor_name_clash_is_renamed_with_a_warning(capsys, model):
    code = main(["synth", str(model), "--sup-name", "lamp", "--json"])
    out, err = capsys.readouterr()
    assert code == 0 and "renamed to 'lamp2'" in err
    assert json.loads(out.strip().splitlines()[-1])["supervisor_name"] == "lamp2"


def test_namespace_wraps_the_controlled_system(capsys, model, tmp_path):
    out_file = tmp_path / "ns.cif"
    code, out, _ = run(capsys, str(model), "--json", "--sup-namespace", "a.b", "-o", str(out_file))
    assert code == 0
    text = out_file.read_text()
    assert text.startswith("group a:\ngroup b:\n// An algebraic") and text.endswith("end\nend\nend\n")
    again = load(out_file)
    assert {a.name for a in again.efa.automata} >= {"a.b.lamp", "a.b.cnt", "a.b.sup"}
    code, out2, _ = run(capsys, str(out_file), "--json")
    assert out2["controlled_states"] == out["controlled_states"] == 10


def test_stats(capsys, model):
    code, out, _ = run(capsys, str(model), "--json", "--stats",
                       "ctrl-sys-states,bdd-perf-max-nodes,bdd-perf-cache,timing,max-memory,bdd-gc-collect")
    s = out["escet_stats"]
    assert s["ctrl-sys-states"] == 10 and s["bdd-perf-max-nodes"] == out["peak_nodes"] > 0
    assert s["bdd-perf-cache"]["lookups"] >= s["bdd-perf-cache"]["hits"] >= 0
    assert s["timing"]["total_seconds"] > 0 and s["max-memory"] > 1 << 20
    assert "bdd-gc-collect" not in s  # accepted, nothing to report
    code, out, _ = run(capsys, str(model), "--json", "--stats", "ctrl-sys-states", "--method", "explicit")
    assert out["escet_stats"] == {"ctrl-sys-states": 10}


def test_accepted_options_keep_the_result(capsys, model):
    code, out, _ = run(capsys, str(model), "--json", "--edge-granularity", "per-edge", "--state-req-invs",
                       "per-edge", "--backward-edge-order", "reverse-model", "--forward-edge-order",
                       "c_x,c_on,c_off", "--bdd-simplify=-guards-plants")
    assert code == 0 and out["controlled_states"] == 10
    assert out["escet"]["bdd_simplify"] == [s for s in out["escet"]["bdd_simplify"] if s != "guards-plants"]
    assert "guards-plants" not in out["escet"]["bdd_simplify"] and len(out["escet"]["bdd_simplify"]) == 8


@pytest.mark.parametrize("argv, message", [
    (["--forward-reach", "maybe"], "--forward-reach: 'maybe' is not on or off"),
    (["--sup-name", "1x"], "--sup-name: '1x' is not a valid CIF identifier"),
    (["--sup-name", "plant"], "--sup-name: 'plant' is not a valid CIF identifier"),
    (["--sup-namespace", "a..b"], "--sup-namespace: 'a..b' is not a dot-separated list"),
    (["--stats", "ctrl-sys-states,nodes"], "--stats: unknown value 'nodes'"),
    (["--bdd-simplify", "guards-plants,+initial-unctrl"], "--bdd-simplify: replacements may not be combined"),
    (["--forward-edge-order", "c_x,nope"], "--forward-edge-order: unknown event 'nope'"),
    (["--backward-edge-order", "c_x,c_x"], "--backward-edge-order: an event is named twice"),
    (["--backward-edge-order", "random:x"], "--backward-edge-order: random:SEED needs"),
])
def test_bad_values_exit_2(capsys, model, argv, message):
    code = main(["synth", str(model), *argv])
    _, err = capsys.readouterr()
    assert code == 2 and message in err and "Traceback" not in err


def test_duplicate_events_allowed_when_asked(capsys, model):
    code, out, _ = run(capsys, str(model), "--json", "--backward-edge-order", "c_x,c_x",
                       "--edge-order-duplicate-events", "allowed")
    assert code == 0


def test_cif_only_options_on_gen_files(capsys, tmp_path):
    from symsup.examples.textbook import small_factory
    from symsup.io.gen import write_gen
    p = small_factory()
    files = []
    for a in p.plants:
        write_gen(a, tmp_path / f"{a.name}.gen")
        files.append(str(tmp_path / f"{a.name}.gen"))
    code = main(["synth", "--plant", *files, "--sup-name", "s"])
    assert code == 2 and "--sup-name applies to CIF models only" in capsys.readouterr().err
    code = main(["synth", "--plant", *files, "-o"])
    assert code == 2 and "-o without a path" in capsys.readouterr().err
    code = main(["synth", "--plant", *files, "--forward-reach", "off", "--json", "-q"])
    assert code == 0 and json.loads(capsys.readouterr().out)["fixpoint_order"] == "ctrl-nb"


def test_namespace_keeps_the_specification_annotations_first(capsys, datasynth, tmp_path):
    tests, _ = datasynth
    out_file = tmp_path / "ns.cif"
    code, out, _ = run(capsys, str(tests / "namespace.cif"), "--json", "--sup-namespace", "x", "-o", str(out_file))
    text = out_file.read_text()
    assert code == 0 and text.index("@@doc") < text.index("group x:")
    code, again, _ = run(capsys, str(out_file), "--json")
    assert code == 0 and again["controlled_states"] == out["controlled_states"] == 16
