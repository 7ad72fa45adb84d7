"""Partial observation on the command line: ``synth --unobservable/--observation``, libFAUDES' ``+o+`` flags in
``.gen`` files, plain CIF models, and ``sensors``; JSON keys, the supervisor written by ``-o``, exit statuses.

The hand example: G: 0 -a-> 1, 0 -b-> 2, 1 -b-> 3 (a uncontrollable, b controllable, all marked) and E:
0 -a-> 1, 0 -b-> 2 (b forbidden after a). Fully observed, supC disables b after a only (3 states); with a
unobservable the supervisor cannot tell ε from a and disables b at the start (K = {ε, a}: 2 states).
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from symsup.cli import main
from symsup.examples.textbook import small_factory
from symsup.explicit import synthesize
from symsup.explicit.language import equivalent
from symsup.io.gen import format_gen, gen_unobservable, read_gen, read_problem, write_gen
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.observation import supervise

G = Automaton.build("G", {"a": False, "b": True}, [("0", "a", "1"), ("0", "b", "2"), ("1", "b", "3")], "0",
                    ["0", "1", "2", "3"])
E = Automaton.build("E", {"a": False, "b": True}, [("0", "a", "1"), ("0", "b", "2")], "0", ["0", "1", "2"])


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv) -> dict:
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    return json.loads(out.strip().splitlines()[-1])


def one_line_error(*argv) -> str:
    """``python -m symsup ARGV``: exit 2, nothing on stdout, one line on stderr, no traceback."""
    r = subprocess.run([sys.executable, "-m", "symsup", *map(str, argv)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr and r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    return lines[0]


@pytest.fixture
def hand(tmp_path):
    """The hand example as G.gen (a System) and E.gen."""
    write_gen(G, tmp_path / "G.gen")
    write_gen(E, tmp_path / "E.gen")
    return ["--plant", tmp_path / "G.gen", "--spec", tmp_path / "E.gen"]


@pytest.fixture
def factory(tmp_path):
    p = small_factory()
    for a in (*p.plants, *p.specs):
        write_gen(a, tmp_path / f"{a.name}.gen")
    return (["--plant", *(tmp_path / f"{a.name}.gen" for a in p.plants),
             "--spec", *(tmp_path / f"{a.name}.gen" for a in p.specs)])


def closed_loop(s: Automaton) -> Automaton:
    """supC(S, G) of the hand example's plant: S ‖ G where S is controllable and nonblocking."""
    return synthesize(Problem([G], [s])).to_automaton()


def test_normal_supervisor_disables_b_at_the_start(capsys, hand, tmp_path):
    out = tmp_path / "S.gen"
    r = run_json(capsys, "synth", *hand, "--unobservable", "a", "-o", out, "-q")
    assert r["method"] == "explicit" and r["observation"] == "normal" and r["empty"] is False
    assert (r["unobservable_events"], r["observable_events"]) == (["a"], ["b"])
    assert (r["controlled_states"], r["controlled_transitions"], r["supervisor_states"]) == (2, 1, 1)
    assert r["plant_states"] == 4 and r["iterations"]["normal"] >= 1 and r["seconds"] >= 0
    assert r["normal"] is True and r["observable"] is True and r["output"] == str(out)
    s = read_gen(out)  # one observer state: a self-looped, b disabled
    assert s.num_states == 1 and s.controllable == {"b"}
    assert [(s.events[e].name, d) for q, e, d in s.transitions] == [("a", 0)]
    loop = closed_loop(s)
    assert (loop.num_states, loop.num_transitions) == (r["controlled_states"], r["controlled_transitions"])
    assert equivalent(loop, supervise(Problem([G], [E]), ["a"]).closed_loop())


def test_relative_observation(capsys, hand, factory):
    r = run_json(capsys, "synth", *hand, "--unobservable", "a", "--observation", "relative", "-q")
    assert r["observation"] == "relative" and "relative" in r["iterations"]
    assert (r["controlled_states"], r["normal"], r["observable"]) == (2, True, True)
    # the factory with m1 unobservable: the relatively observable supervisor keeps more, and is not normal
    normal = run_json(capsys, "synth", *factory, "--unobservable", "m1", "-q")
    relative = run_json(capsys, "synth", *factory, "--unobservable", "m1", "--observation", "relative", "-q")
    assert (normal["controlled_states"], normal["normal"], normal["observable"]) == (6, True, True)
    assert (relative["controlled_states"], relative["normal"], relative["observable"]) == (12, False, True)


@pytest.mark.parametrize("example", ["hand", "factory"])
def test_nothing_unobservable_is_plain_synthesis(capsys, request, tmp_path, example):
    files = request.getfixturevalue(example)
    plain = run_json(capsys, "synth", *files, "--method", "explicit", "-o", tmp_path / "plain.gen", "-q")
    observed = run_json(capsys, "synth", *files, "--observation", "normal", "-o", tmp_path / "obs.gen", "-q")
    assert observed["unobservable_events"] == [] and observed["normal"] is True
    for key in ("plant_states", "controlled_states", "controlled_transitions", "empty", "method"):
        assert observed[key] == plain[key], key
    assert equivalent(read_gen(tmp_path / "plain.gen"), read_gen(tmp_path / "obs.gen"))
    assert observed["controlled_states"] != run_json(capsys, "synth", *files, "--unobservable", "a" if example ==
                                                     "hand" else "m1", "-q")["controlled_states"]


def test_human_output(capsys, hand):
    code, out, _ = run(capsys, "synth", *hand, "--unobservable", "a", "-q")
    assert code == 0
    fields = dict(line.split(None, 1) for line in out.splitlines())
    assert fields["unobservable_events"] == "['a']" and fields["controlled_states"] == "2"


def test_unknown_event_exit_2(hand):
    line = one_line_error("synth", *hand, "--unobservable", "a,zz", "-q")
    assert "zz" in line and "no plant has" in line and "G.gen" in line


@pytest.mark.parametrize("flags, words", [
    (["--method", "symbolic"], ["explicit", "symbolic"]),
    (["--method", "modular"], ["explicit", "modular"]),
    (["--reduce"], ["--reduce"]),
    (["--minimal", "x.gen"], ["--minimal"]),
    (["--exploration-strategy", "saturation"], ["--exploration-strategy"]),
    (["-o", "S.cif"], ["S.cif", ".gen"]),
])
def test_what_partial_observation_does_not_take(capsys, hand, tmp_path, flags, words):
    flags = [str(tmp_path / f) if f.endswith((".cif", ".gen")) else f for f in flags]
    code, out, err = run(capsys, "synth", *hand, "--unobservable", "a", *flags, "-q")
    assert code == 2 and out == "" and all(w in err for w in words), err


def test_explicit_method_accepted_and_full_refuses_unobservable(capsys, hand):
    assert run_json(capsys, "synth", *hand, "--unobservable", "a", "--method", "explicit",
                    "-q")["controlled_states"] == 2
    code, _, err = run(capsys, "synth", *hand, "--unobservable", "a", "--observation", "full", "-q")
    assert code == 2 and "full" in err


# -- observability declared in .gen files (libFAUDES AttributeCFlags) ---------------------------------------
def test_gen_unobservable_flags():
    text = format_gen(G).replace('"a"\n', '"a" +o+\n').replace('"b" +C+', '"b" +Co+')
    assert gen_unobservable(text) == {"a", "b"}
    assert gen_unobservable(format_gen(G).replace('"a"\n', '"a" +oO+\n')) == set()  # applied in order
    assert gen_unobservable(format_gen(G)) == set()
    xml = ('<?xml version="1.0"?>\n<Generator ftype="System"><Alphabet><Event name="a"><Observable value="false"/>'
           '</Event><Event name="b"><Controllable/><Observable/></Event></Alphabet><StateSet><State id="1">'
           '<Initial/></State></StateSet><TransitionRelation/></Generator>')
    assert gen_unobservable(xml) == {"a"}


def test_plus_o_flag_in_the_plant_file_is_honoured(capsys, tmp_path):
    write_gen(E, tmp_path / "E.gen")
    (tmp_path / "G.gen").write_text(format_gen(G).replace('"a"\n', '"a" +o+\n'))
    files = ["--plant", tmp_path / "G.gen", "--spec", tmp_path / "E.gen"]
    assert read_problem([str(tmp_path / "G.gen")], []).plants[0].controllable == {"b"}  # +o+ leaves Σc alone
    r = run_json(capsys, "synth", *files, "-q")
    assert r["unobservable_events"] == ["a"] and r["controlled_states"] == 2 and r["method"] == "explicit"
    r = run_json(capsys, "synth", *files, "--unobservable", "b", "-q")  # the union of flag and option
    assert r["unobservable_events"] == ["a", "b"] and r["empty"] is True and r["normal"] is None
    full = run_json(capsys, "synth", *files, "--observation", "full", "-q")
    assert full["controlled_states"] == 3 and "unobservable_events" not in full
    code, _, err = run(capsys, "synth", *files, "--method", "symbolic", "-q")
    assert code == 2 and "+o+" in err and "--observation full" in err


def test_faudes_written_unobservable_event(capsys, tmp_path):
    faudes = pytest.importorskip("faudes")
    g = faudes.System()
    g.Name("G")
    g.InsUncontrollableEvent("a")
    g.ClrObservable("a")
    g.InsControllableEvent("b")
    x = [g.InsState(str(i)) for i in range(4)]
    for s, e, d in [(0, "a", 1), (0, "b", 2), (1, "b", 3)]:
        g.SetTransition(x[s], g.EventIndex(e), x[d])
    g.SetInitState(x[0])
    for q in x:
        g.SetMarkedState(q)
    write_gen(E, tmp_path / "E.gen")
    for name, write in (("G.gen", g.Write), ("GX.gen", g.XWrite)):
        write(str(tmp_path / name))
        r = run_json(capsys, "synth", "--plant", tmp_path / name, "--spec", tmp_path / "E.gen", "-q")
        assert (r["unobservable_events"], r["controlled_states"], r["supervisor_states"]) == (["a"], 2, 1), name


# -- CIF -------------------------------------------------------------------------------------------------------
def test_plain_cif_model(capsys, tmp_path):
    from symsup.cif.problem import problem_cif
    model = tmp_path / "m.cif"
    model.write_text(problem_cif(Problem([G], [E])))
    r = run_json(capsys, "synth", model, "--unobservable", "a", "-o", tmp_path / "S.gen", "-q")
    assert (r["controlled_states"], r["controlled_transitions"], r["normal"]) == (2, 1, True)
    assert equivalent(closed_loop(read_gen(tmp_path / "S.gen")), supervise(Problem([G], [E]), ["a"]).closed_loop())
    code, _, err = run(capsys, "synth", model, "--unobservable", "a", "-o", tmp_path / "x.cif", "-q")
    assert code == 2 and ".gen" in err
    sensors = run_json(capsys, "sensors", model, "--candidates", "a,b")
    assert sensors["cheapest"]["sensors"] == ["a"]


def test_cif_model_with_data_is_refused(tmp_path):
    model = tmp_path / "d.cif"
    model.write_text("plant automaton p:\n  disc int[0..2] x = 0;\n  uncontrollable u;\n"
                     "  location: initial; marked; edge u do x := 1;\nend\n")
    line = one_line_error("synth", model, "--unobservable", "p.u", "-q")
    assert "d.cif" in line and "not a plain-automata model" in line and "p.x" in line


# -- sensors ----------------------------------------------------------------------------------------------------
def test_sensors_json(capsys, hand):
    r = run_json(capsys, "sensors", *hand, "--candidates", "a,b")
    assert r["candidates"] == ["a", "b"] and r["exhaustive"] is True and r["supervisor_states"] == 3
    assert r["minimal_sensor_sets"] == [{"sensors": ["a"], "dropped": ["b"], "cost": 1.0}]
    assert r["cheapest"] == {"sensors": ["a"], "dropped": ["b"], "cost": 1.0}
    default = run_json(capsys, "sensors", *hand)  # the uncontrollable events: a only
    assert default["candidates"] == ["a"] and default["cheapest"]["sensors"] == ["a"]
    costly = run_json(capsys, "sensors", *hand, "--candidates", "a,b", "--costs", "a=2.5")
    assert costly["cheapest"]["cost"] == 2.5


def test_sensors_max_tests(capsys, factory):
    full = run_json(capsys, "sensors", *factory, "--candidates", "a1,b1,a2,b2,m1,m2")
    cut = run_json(capsys, "sensors", *factory, "--candidates", "a1,b1,a2,b2,m1,m2", "--max-tests", "1")
    assert full["exhaustive"] is True and cut["exhaustive"] is False and cut["tests"] < full["tests"]


def test_sensors_table(capsys, hand):
    code, out, _ = run(capsys, "sensors", *hand, "--candidates", "a,b", "--costs", "a=3")
    assert code == 0
    lines = out.splitlines()
    assert lines[0].split(None, 1) == ["candidates", "a, b"]
    assert lines[-2].split() == ["cost", "sensors", "unobserved"] and lines[-1].split() == ["3", "a", "b"]


@pytest.mark.parametrize("flags, words", [
    (["--candidates", "a,zz"], ["zz", "no plant has"]),
    (["--costs", "b=2"], ["b", "not sensor candidates"]),
    (["--costs", "zz=2"], ["zz", "no plant has"]),
    (["--costs", "a=-1"], ["--costs", "a=-1"]),
    (["--costs", "a"], ["--costs"]),
    (["--max-tests", "0"], ["--max-tests"]),
])
def test_sensors_bad_input(hand, flags, words):
    """Exit 2, no traceback, the cause on stderr's last line (argparse's usage errors print the usage first)."""
    r = subprocess.run([sys.executable, "-m", "symsup", "sensors", *map(str, hand), *flags], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stdout == "", r.stderr
    line = r.stderr.splitlines()[-1]
    assert all(w in line for w in words), line


def test_sensors_bad_file(tmp_path):
    bad = tmp_path / "bad.gen"
    bad.write_text("<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n<TransRel>\nx a y\n"
                   "</TransRel>\n<InitStates> x </InitStates>\n</Generator>\n")
    line = one_line_error("sensors", "--plant", bad)
    assert line.startswith(f"{bad}:5:") and "y" in line


def test_unobservable_repeated_adds_up(capsys, hand):
    r = run_json(capsys, "synth", *hand, "--unobservable", "a", "--unobservable", "b", "-q")
    assert r["unobservable_events"] == ["a", "b"] and r["empty"] is True and r["observable"] is None
