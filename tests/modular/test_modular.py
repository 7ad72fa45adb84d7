"""Local modular synthesis against the monolithic supervisor: decomposition, language equality where the local
supervisors are nonconflicting, conflicts with replayed witnesses, the Supervisor views, files and the CLI."""
from __future__ import annotations

import itertools
import json

import pytest

import symsup
from symsup.errors import InputError
from symsup.examples.random_models import random_problem, varied_parameters
from symsup.examples.textbook import small_factory, small_factory_chain, transfer_line, transfer_line_chain
from symsup.io.gen import read_gen, write_gen
from symsup.explicit.language import equivalent
from symsup.modular import modules, subsystems, synthesize_modular
from symsup.modular.cli import run
from symsup.modular.families import forks_as_specs, two_resources
from symsup.model.automaton import Automaton

from helpers import assert_matches_monolithic, assert_witness_replays, psr_problem

SEQ = dict(parallel=False)


def _line(name: str, events: list[str]) -> Automaton:
    return Automaton.build(name, {e: True for e in events},
                           [(str(k), e, str(k + 1)) for k, e in enumerate(events)], "0", [str(len(events))])


def test_local_plant_is_the_whole_subsystem():
    """A spec on A's event gets A and B (they share b) and C (shares c with B), not D."""
    from symsup.model.problem import Problem
    a, b, c, d = _line("A", ["a", "b"]), _line("B", ["b", "c"]), _line("C", ["c"]), _line("D", ["d"])
    spec = _line("E", ["a"])
    p = Problem([a, b, c, d], [spec, _line("F", ["d"])])
    assert subsystems(p.plants) == [0, 0, 0, 1]
    assert [m.plants for m in modules(p)] == [(0, 1, 2), (3,)]
    assert [m.plants for m in modules(p, [["E", "F"]])] == [(0, 1, 2, 3)]
    with pytest.raises(InputError):
        modules(p, [["E"]])


def test_small_factory():
    r = synthesize_modular(small_factory(), **SEQ)
    assert r.nonconflicting and r.witness is None
    assert r.controlled_states == 12 and r.controlled_transitions == 24
    assert_matches_monolithic(small_factory(), r)
    s = r.summary()
    assert [m["specs"] for m in s["modules"]] == [["BUF"], ["BR"]]
    assert s["modules"][0]["plants"] == ["M1", "M2"]
    assert {"modules", "nonconflicting", "controlled_states", "module_seconds"} <= set(s)


@pytest.mark.parametrize("make", [lambda: small_factory(2), lambda: small_factory_chain(3, 1),
                                  lambda: small_factory_chain(4, 2)], ids=["sf2", "chain3", "chain4"])
def test_families_nonconflicting(make):
    problem = make()
    r = synthesize_modular(problem, **SEQ)
    assert r.nonconflicting
    assert_matches_monolithic(problem, r)


def test_transfer_line_conflicts_unless_its_buffers_are_one_module():
    """The classic conflict of the transfer line's buffer modules (the test unit returns parts to B1)."""
    problem = transfer_line()
    r = synthesize_modular(problem, **SEQ)
    assert not r.nonconflicting
    assert_witness_replays(r)
    joined = synthesize_modular(problem, groups=[["B1", "B2"]], **SEQ)
    assert joined.nonconflicting and joined.controlled_states == 28
    assert_matches_monolithic(problem, joined)
    chain = transfer_line_chain(2)
    stages = synthesize_modular(chain, groups=[["B1_1", "B2_1"], ["B1_2", "B2_2"], ["L2"]], **SEQ)
    assert stages.nonconflicting
    assert_matches_monolithic(chain, stages)


def test_two_resources_conflict():
    r = synthesize_modular(two_resources(), **SEQ)
    assert not r.nonconflicting
    assert sorted(r.witness) == ["a1", "b2"]
    assert_witness_replays(r)
    assert r.summary()["witness"] == r.witness
    assert symsup.synthesize(two_resources()).controlled_states == r.controlled_states - 1


@pytest.mark.parametrize("n", [2, 3, 4])
def test_dining_philosophers_forks_conflict(n):
    r = synthesize_modular(forks_as_specs(n), **SEQ)
    assert not r.nonconflicting and len(r.witness) == n
    assert_witness_replays(r)
    assert all(len(m.plants) == (1 if n == 1 else 2) for m in r.modules)


@pytest.mark.parametrize("seed", range(30))
def test_random_psr_problems(seed):
    """Asynchronous subsystems: the local plants are proper parts of G."""
    problem = psr_problem(seed)
    r = synthesize_modular(problem, **SEQ)
    if r.nonconflicting:
        assert_matches_monolithic(problem, r)
    else:
        assert_witness_replays(r)


def test_random_psr_problems_mostly_decompose_and_agree():
    agree = proper = 0
    for seed in range(30):
        r = synthesize_modular(psr_problem(seed), **SEQ)
        agree += r.nonconflicting
        proper += any(len(m.plants) < len(r.problem.plants) for m in r.modules)
    assert agree >= 15 and proper >= 20, (agree, proper)


@pytest.mark.parametrize("seed", range(50))
def test_random_problems(seed):
    """The differential suite's generator (plants mostly sharing events: local plants often all of G)."""
    problem = random_problem(seed, **varied_parameters(seed))
    r = synthesize_modular(problem, **SEQ)
    if r.nonconflicting:
        assert_matches_monolithic(problem, r)
    else:
        assert_witness_replays(r)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(50, 400))
def test_random_problems_slow(seed):
    for problem in (random_problem(seed, **varied_parameters(seed)), psr_problem(seed)):
        r = synthesize_modular(problem, **SEQ)
        if r.nonconflicting:
            assert_matches_monolithic(problem, r)
        else:
            assert_witness_replays(r)


def test_explicit_engine_modules():
    problem = small_factory_chain(3, 1)
    r = synthesize_modular(problem, method="explicit", **SEQ)
    assert r.nonconflicting and r.engine == "explicit"
    assert_matches_monolithic(problem, r, method="explicit")


def test_supervisor_views_agree_with_monolithic():
    problem = small_factory()
    r = synthesize_modular(problem, **SEQ)
    mono = symsup.synthesize(problem)
    names = [n for n, _ in problem.efa.events]
    for row in mono.state_tuples().tolist():
        assert r.contains(row)
        assert r.disabled_events(row) == mono.disabled_events(row)
        for n in names:
            assert r.enabled(n, row) == mono.enabled(n, row)
    assert r.disabled_counts() == mono.disabled_counts()
    sizes = [a.num_states for a in problem.components]
    for row in itertools.product(*map(range, sizes)):
        assert r.contains(row) == mono.contains(row), row
    assert r.initial_count() == 1 and not r.initial_restricted()


def test_empty_local_supervisor_empties_the_result():
    from symsup.model.problem import Problem
    plant = Automaton.build("G", {"u": False}, [("0", "u", "1")], "0", ["1"])
    never = Automaton.build("E", {"u": False}, [], "0", ["0"])
    r = synthesize_modular(Problem([plant], [never]), **SEQ)
    assert r.empty and r.nonconflicting and r.controlled_states == 0
    assert r.state_tuples().shape == (0, 2)


def test_gen_files_round_trip(tmp_path):
    r = synthesize_modular(small_factory(), **SEQ)
    paths = r.write_gen_files(tmp_path)
    assert [p.name for p in paths] == ["S_BUF.gen", "S_BR.gen"]
    for p, local in zip(paths, r.local):
        assert equivalent(read_gen(p), local.automaton)


@pytest.mark.parametrize("as_json", [True, False])
def test_cli_run(tmp_path, capsys, as_json):
    p = small_factory()
    for a in p.components:
        write_gen(a, tmp_path / f"{a.name}.gen")
    code = run([str(tmp_path / "M1.gen"), str(tmp_path / "M2.gen")],
               [str(tmp_path / "BUF.gen"), str(tmp_path / "BR.gen")], "symbolic", None, as_json, workers=1)
    out = capsys.readouterr().out
    assert code == 0
    if as_json:
        s = json.loads(out)
        assert s["nonconflicting"] is True and s["controlled_states"] == 12
        assert [m["specs"] for m in s["modules"]] == [["BUF"], ["BR"]]
        assert {"name", "specs", "plants", "controlled_states", "seconds"} <= set(s["modules"][0])
        assert "module_seconds" in s and "witness" not in s
    else:
        assert "2 modules, nonconflicting" in out and "controlled states 12" in out
    run([str(tmp_path / "M1.gen"), str(tmp_path / "M2.gen")], [str(tmp_path / "BUF.gen"), str(tmp_path / "BR.gen")],
        "explicit", None, True, workers=1, groups=[["BUF", "BR"]], output_dir=str(tmp_path / "out"))
    s = json.loads(capsys.readouterr().out)
    assert [m["specs"] for m in s["modules"]] == [["BUF", "BR"]] and s["controlled_states"] == 12
    assert s["output"] == [str(tmp_path / "out" / "S_BUF+BR.gen")]


def test_bad_arguments():
    with pytest.raises(InputError):
        synthesize_modular(small_factory(), method="modular")
    with pytest.raises(InputError):
        synthesize_modular(small_factory(), workers=0)


def test_local_plant_needs_the_whole_subsystem():
    """E forbids c after a; in A, a then u then c (u, c uncontrollable).  A alone would disable a; in G, u needs
    B's b first (B shares u with A, no event with E), which the supervisor disables: supC allows a.  Only a
    local plant holding B sees that."""
    from symsup.model.problem import Problem
    a = Automaton.build("A", {"a": True, "u": False, "c": False}, [("0", "a", "1"), ("1", "u", "2"),
                                                                   ("2", "c", "3")], "0", ["0", "1"])
    b = Automaton.build("B", {"b": True, "u": False}, [("0", "b", "1"), ("1", "u", "0")], "0", ["0", "1"])
    e = Automaton.build("E", {"a": True, "c": False}, [("0", "a", "1"), ("0", "c", "0")], "0", ["0", "1"])
    problem = Problem([a, b], [e])
    r = synthesize_modular(problem, **SEQ)
    assert r.modules[0].plants == (0, 1) and r.nonconflicting
    assert r.enabled("a", [0, 0, 0])
    assert_matches_monolithic(problem, r)


def test_without_distributed(monkeypatch):
    """Sequential runs need no Dask; a parallel one names the missing package."""
    import sys
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert synthesize_modular(small_factory(), workers=1).controlled_states == 12
    with pytest.raises(InputError, match="distributed"):
        synthesize_modular(small_factory(), workers=2)
