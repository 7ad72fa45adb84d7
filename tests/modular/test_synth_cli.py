"""``symsup synth --method modular|multilevel``: the command line runs the modular engine on .gen files (the
same count as monolithic supC on the Small Factory), writes the local supervisors with ``-o DIR``, and refuses a
CIF model with exit status 2."""
from __future__ import annotations

import json

import pytest

from symsup.cli import main


@pytest.fixture
def factory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["example", "small-factory", "."]) == 0
    return ["--plant", "M1.gen", "M2.gen", "--spec", "BUF.gen", "BR.gen"]


def test_modular_json_has_the_modules_and_the_monolithic_count(factory, capsys):
    capsys.readouterr()
    assert main(["synth", *factory, "--method", "symbolic", "--json", "-q"]) == 0
    mono = json.loads(capsys.readouterr().out)
    assert main(["synth", *factory, "--method", "modular", "--workers", "1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert [m["specs"] for m in s["modules"]] == [["BUF"], ["BR"]] and s["nonconflicting"] is True
    assert s["controlled_states"] == mono["controlled_states"] == 12 and "module_seconds" in s


def test_multilevel_writes_each_local_supervisor(factory, tmp_path, capsys):
    assert main(["synth", *factory, "--method", "multilevel", "--workers", "1", "--module-engine", "explicit",
                 "-o", str(tmp_path / "sups")]) == 0
    assert "nonconflicting" in capsys.readouterr().out
    assert [p.suffix for p in (tmp_path / "sups").iterdir()] == [".gen"]


def test_a_cif_model_is_refused(tmp_path, capsys):
    (tmp_path / "m.cif").write_text("plant automaton p: controllable a; location: initial; marked; edge a; end\n")
    assert main(["synth", str(tmp_path / "m.cif"), "--method", "modular"]) == 2
    assert "--method modular takes .gen files (--plant/--spec), not a CIF model" in capsys.readouterr().err


def test_synthesize_takes_the_composite_methods():
    import symsup
    from symsup.examples.textbook import small_factory
    from symsup.modular.result import ModularResult

    for method in ("modular", "multilevel"):
        result = symsup.synthesize(small_factory(), method=method, engine="explicit", workers=1)
        assert isinstance(result, ModularResult) and result.controlled_states == 12, method
    with pytest.raises(symsup.InputError, match="unknown option 'groups' for the symbolic engine"):
        symsup.synthesize(small_factory(), method="multilevel", groups=[["BUF"]])
    with pytest.raises(symsup.InputError, match="modular synthesis takes a Problem"):
        symsup.synthesize("model.cif", method="modular")
