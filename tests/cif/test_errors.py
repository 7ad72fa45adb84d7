"""Bad and unsupported input: clean InputErrors with file, line and column."""
from __future__ import annotations

from pathlib import Path

import pytest

from symsup.cif import load
from symsup.errors import InputError

PLANT = ("plant p:\n  controllable c;\n  disc int[0..3] x;\n  location:\n    initial;\n    marked;\n"
         "    edge c do x := x + 1;\nend\n")


def _load(tmp_path: Path, text: str):
    f = tmp_path / "m.cif"
    f.write_text(text)
    return load(f)


def test_valid_model_loads(tmp_path: Path) -> None:
    efa = _load(tmp_path, PLANT).efa
    assert [v.name for v in efa.variables] == ["p.x"]
    assert efa.events == [("p.c", True)]


@pytest.mark.parametrize("text, message, line", [
    ("plant p:\n  location:\n    initial\nend\n", "syntax error", 4),
    (PLANT + "cont t = 0 der 1;\n", "unsupported: continuous variable", 9),
    (PLANT.replace("controllable c;", "event c;"), "unsupported: event without controllability", 2),
    (PLANT + "automaton q:\n  location:\n    initial;\nend\n", "unsupported: automaton without a supervisory kind", 9),
    (PLANT.replace("edge c do", "edge tau do"), "unsupported: tau event", 7),
    (PLANT.replace("x + 1", "x + 1.5"), "unsupported: real number", 7),
    (PLANT.replace("x + 1", "y + 1"), "unknown name 'y'", 7),
    (PLANT.replace("x + 1", "true"), "type error", 7),
    (PLANT.replace("int[0..3] x", "int x"), "unsupported: variable 'x' of unbounded type int", 3),
    (PLANT + "invariant p.x > 1;\n", "unsupported: invariant without a supervisory kind", 9),
    (PLANT + "const int[0..2] k = 5;\n", "out of range", 9),
    (PLANT.replace("edge c do x := x + 1;", "edge c do x := x + 1;\n    edge c when x > 0;"),
     "unsupported: nondeterministic controllable event", None),
])
def test_rejections(tmp_path: Path, text: str, message: str, line: int | None) -> None:
    with pytest.raises(InputError) as exc:
        model = _load(tmp_path, text)
        from symsup import synthesize
        synthesize(model)
    assert message in exc.value.message
    if line is not None:
        assert exc.value.line == line
        assert exc.value.file.endswith("m.cif")


@pytest.mark.parametrize("expr, where, shown", [
    ("2147483648", (2, 15), "2147483648"),                # a literal past INT_MAX
    ("2147483647 + 1", (2, 26), "2147483648"),            # folded arithmetic, at its operator
    ("-2147483647 - 2", (2, 27), "-2147483649"),
    ("f(100)", (1, 54), "6227020800"),  # a function evaluated at load time: its first product past INT_MAX (13!)
])
def test_integer_overflow_is_an_error_at_its_expression(tmp_path: Path, expr: str, where: tuple[int, int],
                                                         shown: str) -> None:
    """CIF's int is 32-bit: a constant outside −2^31..2^31−1 is an error at the expression that made it (found by
    the slow fuzz run: 100! reached the explicit engine's int64 arrays as an OverflowError)."""
    fact = "func int f(int n): if n <= 1: return 1; end return n * f(n - 1); end\n"
    with pytest.raises(InputError) as exc:
        _load(tmp_path, fact + f"const int k = {expr};\n" + PLANT)
    assert exc.value.message == f"integer overflow: {shown} is outside CIF's int range -2147483648..2147483647"
    assert (exc.value.line, exc.value.column) == where and exc.value.file.endswith("m.cif")


def test_int_extremes_are_in_range(tmp_path: Path) -> None:
    efa = _load(tmp_path, "const int k = -2147483648;\nconst int m = 2147483647;\n" +
                PLANT.replace("int[0..3] x;", "int[-2147483648..2147483647] x = k + m;")).efa
    assert (efa.variables[0].low, efa.variables[0].high) == (-2 ** 31, 2 ** 31 - 1)
