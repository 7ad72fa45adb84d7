"""The command line as a user meets it: output paths checked before any work, suffixes that match the format
written, option values checked by the parser, hints for a .gen file given as a CIF model, and
``symsup example``."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from symsup.cli import main
from symsup.examples.catalogue import EXAMPLES, example_files

CIF = "plant automaton p:\n  controllable c;\n  location l: initial; marked; edge c;\nend\n"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def factory(tmp_path: Path, capsys) -> dict[str, list[str]]:
    """The Small Factory written by ``symsup example``."""
    code, out, _ = run(capsys, "example", "small-factory", str(tmp_path / "sf"))
    assert code == 0 and out.split() == [str(tmp_path / "sf" / f) for f in ("M1.gen", "M2.gen", "BUF.gen", "BR.gen")]
    d = tmp_path / "sf"
    return {"plant": [str(d / "M1.gen"), str(d / "M2.gen")], "spec": [str(d / "BUF.gen"), str(d / "BR.gen")]}


@pytest.fixture
def no_synthesis(monkeypatch):
    """Fail any synthesis: an output error must be found before it."""
    def refuse(*args, **kwargs):
        raise AssertionError("synthesis ran before the output was checked")
    monkeypatch.setattr("symsup.synthesize", refuse)
    monkeypatch.setattr("symsup.explicit.synthesize", refuse)


def _bad_outputs(tmp_path: Path, suffix: str) -> dict[str, str]:
    (tmp_path / "adir").mkdir()
    return {str(tmp_path / "missing" / f"x{suffix}"): "no such directory",
            str(tmp_path / "adir"): "is a directory",
            f"/proc/self/x{suffix}": "cannot write in"}


def _check_refused(code: int, err: str, path: str, message: str) -> None:
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith(f"{path}: ") and message in lines[0] and "internal error" not in err


def test_synth_gen_output_checked_before_synthesis(capsys, tmp_path, factory, no_synthesis) -> None:
    for path, message in _bad_outputs(tmp_path, ".gen").items():
        for extra in ([], ["--reduce"]):
            code, _, err = run(capsys, "synth", "--plant", *factory["plant"], "--spec", *factory["spec"],
                               "-o", path, *extra)
            _check_refused(code, err, path, message)


def test_synth_cif_output_checked_before_synthesis(capsys, tmp_path, no_synthesis) -> None:
    model = tmp_path / "m.cif"
    model.write_text(CIF)
    for path, message in _bad_outputs(tmp_path, ".cif").items():
        code, _, err = run(capsys, "synth", str(model), "-o", path)
        _check_refused(code, err, path, message)


def test_dot_and_explain_outputs_checked_before_synthesis(capsys, tmp_path, factory, no_synthesis) -> None:
    problem = ["--plant", *factory["plant"], "--spec", *factory["spec"]]
    for path, message in _bad_outputs(tmp_path, ".dot").items():
        code, _, err = run(capsys, "dot", *problem, "-o", path)
        _check_refused(code, err, path, message)
        code, _, err = run(capsys, "explain", *problem, "--state", "I.I.0.0", "--event", "a2", "--dot", path)
        _check_refused(code, err, path, message)


@pytest.mark.parametrize("case", ["cif-as-gen", "gen-as-cif", "reduce-as-cif", "empty"])
def test_output_suffix_must_match_the_format(capsys, tmp_path, factory, no_synthesis, case) -> None:
    model = tmp_path / "m.cif"
    model.write_text(CIF)
    argv, path, message = {
        "cif-as-gen": ([str(model)], str(tmp_path / "out.gen"), "controlled system as CIF (.cif)"),
        "gen-as-cif": (["--plant", *factory["plant"]], str(tmp_path / "out.cif"), "the supervisor as .gen"),
        "reduce-as-cif": (["--plant", *factory["plant"], "--reduce"], str(tmp_path / "out.cif"),
                          "reduced supervisor as .gen"),
        "empty": ([str(model)], "", "-o: the output path is empty"),
    }[case]
    code, out, err = run(capsys, "synth", *argv, "-o", path)
    assert code == 2 and message in err and "internal error" not in err and not out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.cif", "sf"]


@pytest.mark.parametrize("option, value", [("--time-limit", "nan"), ("--time-limit", "inf"),
                                           ("--time-limit", "0"), ("--time-limit", "-1"),
                                           ("--time-limit", "soon"), ("--max-nodes", "0"),
                                           ("--max-nodes", "1.5")])
def test_budget_values_checked_by_the_parser(capsys, factory, option, value) -> None:
    with pytest.raises(SystemExit) as info:
        main(["synth", "--plant", *factory["plant"], option, value])
    err = capsys.readouterr().err
    assert info.value.code == 2 and f"argument {option}: expected a positive" in err and repr(value) in err


def test_symsup_synthesize_refuses_non_finite_time_limits() -> None:
    import symsup
    from symsup.errors import InputError
    from symsup.examples.textbook import small_factory
    for value in (float("nan"), float("inf")):
        with pytest.raises(InputError, match="time_limit: expected a positive finite number"):
            symsup.synthesize(small_factory(), time_limit=value)


def test_a_gen_file_given_as_a_cif_model_gets_a_hint(capsys, factory) -> None:
    for command in ("synth", "explain"):
        code, _, err = run(capsys, command, factory["plant"][0])
        assert code == 2 and "syntax error" in err and "--plant P.gen ... --spec E.gen" in err, err


def test_a_missing_cif_model_is_named_once(capsys, tmp_path) -> None:
    path = str(tmp_path / "none.cif")
    code, _, err = run(capsys, "synth", path)
    assert code == 2 and err.strip() == f"{path}: cannot read: No such file or directory"


def test_explain_takes_quiet_as_synth_does(capsys, factory, monkeypatch) -> None:
    """-q: no progress callback reaches the engine (as synth -q); without it, progress goes to stderr."""
    import symsup
    seen = []
    real = symsup.synthesize
    monkeypatch.setattr("symsup.synthesize", lambda m, **kw: (seen.append(kw.get("progress")), real(m, **kw))[1])
    problem = ["--plant", *factory["plant"], "--spec", *factory["spec"]]
    for quiet in (["-q"], []):
        code, out, err = run(capsys, "explain", *problem, "--state", "I.I.0.0", "--event", "a2", "--json", *quiet)
        assert code == 0 and json.loads(out)["summary"] == "BUF forbids a2 at I.I.0.0"
    assert seen[0] is None and callable(seen[1])
    seen[1]("progress line")
    assert capsys.readouterr().err == "progress line\n"


def test_example_lists_and_writes_every_example(capsys, tmp_path) -> None:
    code, out, _ = run(capsys, "example")
    assert code == 0 and [ln.split()[0] for ln in out.splitlines()] == list(EXAMPLES)
    for name in EXAMPLES:
        code, out, _ = run(capsys, "example", name, str(tmp_path / name))
        files = example_files(name)
        assert code == 0 and out.split() == [str(tmp_path / name / f) for f in files]
        assert {p.name: p.read_text() for p in (tmp_path / name).iterdir()} == files


def test_example_files_solve_as_the_textbook_says(capsys, tmp_path) -> None:
    """The written files give Wonham's SUPER (12, 24), the seed's 277,830-state supervisor (as .gen and as
    CIF), 3^3 − 2 dining-philosopher states, and A_task admitted, A_retry not."""
    for name in EXAMPLES:
        run(capsys, "example", name, str(tmp_path))
    d = str(tmp_path)
    sf = ["--plant", f"{d}/M1.gen", f"{d}/M2.gen", "--spec", f"{d}/BUF.gen", f"{d}/BR.gen"]
    m4 = ["--plant", *sorted(str(p) for p in tmp_path.glob("plant_*.gen")),
          "--spec", *sorted(str(p) for p in tmp_path.glob("spec_*.gen"))]
    dp = ["--plant", *(f"{d}/{x}{i}.gen" for x in "PF" for i in range(3))]
    cases = [(sf, (12, 24)), (m4, (277830, 3040425)), ([f"{d}/manipulation4.cif"], (277830, 3040425)),
             (dp, (25, None))]
    for argv, (states, transitions) in cases:
        code, out, _ = run(capsys, "synth", *argv, "--json", "-q")
        result = json.loads(out)
        assert code == 0 and result["controlled_states"] == states
        assert transitions is None or result["controlled_transitions"] == transitions
    for a, admitted in (("A_task", True), ("A_retry", False)):
        code, out, _ = run(capsys, "synth", *m4, "--minimal", f"{d}/{a}.gen", "--json", "-q")
        assert code == 0 and json.loads(out)["minimal_admitted"] is admitted


def test_example_refuses_a_file_as_directory(capsys, tmp_path) -> None:
    (tmp_path / "f").write_text("")
    code, _, err = run(capsys, "example", "small-factory", str(tmp_path / "f"))
    assert code == 2 and err.strip() == f"{tmp_path / 'f'}: not a directory"


class _Clock:
    """A clock for symsup.cli: ``step`` seconds later at every reading."""

    def __init__(self, step: float):
        self.now, self.step = 1000.0, step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def test_work_after_synthesis_gets_the_time_left(capsys, factory, monkeypatch) -> None:
    """--time-limit bounds the whole command: counting the plant's states and reduction get what is left, and
    nothing left is exit status 3."""
    import symsup.synthesis
    import symsup.reduction
    seen = {}
    real_count, real_reduce = symsup.synthesis.plant_states, symsup.reduction.reduce
    monkeypatch.setattr(symsup.synthesis, "plant_states",
                        lambda m, **kw: (seen.setdefault("count", kw.get("time_limit")), real_count(m, **kw))[1])
    monkeypatch.setattr(symsup.reduction, "reduce",
                        lambda sup, **kw: (seen.setdefault("reduce", kw.get("time_limit")), real_reduce(sup, **kw))[1])
    monkeypatch.setattr("symsup.cli._clock", _Clock(2.0))
    problem = ["--plant", *factory["plant"], "--spec", *factory["spec"]]
    code, out, err = run(capsys, "synth", *problem, "--time-limit", "9", "--reduce", "--json", "-q")
    assert code == 0, err
    assert seen["count"] == pytest.approx(7.0) and seen["reduce"] == pytest.approx(3.0)
    monkeypatch.setattr("symsup.cli._clock", _Clock(5.0))
    code, out, err = run(capsys, "synth", *problem, "--time-limit", "4", "--json", "-q")
    assert code == 3 and err.strip() == "symsup: time limit of 4 s exceeded" and not out
