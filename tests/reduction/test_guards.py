"""Reduced guards (symbolic route, ``symsup.reduction.guards``): each reduced g_σ equals [ξ(x, σ)!] at every x ∈ X
where the plant enables σ (checked on the explicit engine's supervisor), sizes only shrink, and driving the
plant with the reduced guards alone (specifications as observers) reaches exactly X with no violation."""
from __future__ import annotations

from collections import deque

import json

import pytest

from symsup import synthesize
from symsup.cli import main
from symsup.examples.random_models import random_problem
from symsup.examples.textbook import dining_philosophers, small_factory, small_factory_chain, transfer_line
from symsup.reduction.guards import reduced_guards, summary

MODELS = {"small_factory": small_factory, "transfer_line": transfer_line,
          "philosophers_5": lambda: dining_philosophers(5), "factory_chain_3_2": lambda: small_factory_chain(3, 2)}


def _exact_on_care(sym, exp, guards) -> int:
    """Assert g_σ(x) = [ξ(x, σ)!] wherever x ∈ X and the plant enables σ; return the points checked."""
    src, ev, _ = exp.transitions()
    has = set(zip(src.tolist(), ev.tolist()))
    names = [n for n, _ in exp.model.events]
    checked = 0
    for x, row in enumerate(exp.state_tuples().tolist()):
        for name, g in guards.items():
            if exp.plant_enables(name, row):
                assert sym._holds(g, row) == ((x, names.index(name)) in has), (name, row)
                checked += 1
    return checked


@pytest.mark.parametrize("name", list(MODELS))
def test_reduced_guards_exact_on_care_set(name):
    problem = MODELS[name]()
    sym, exp = synthesize(problem), synthesize(problem, method="explicit")
    guards, sizes, _ = reduced_guards(sym)
    assert set(guards) == {n for n, c in sym.model.events if c}
    assert _exact_on_care(sym, exp, guards) > 0
    for s in sizes:
        assert s.reduced <= s.restricted <= s.full and s.variables_reduced <= s.variables_full


def test_variable_elimination_shrinks_some_guard():
    sizes = reduced_guards(synthesize(small_factory()))[1]
    assert sum(s.reduced for s in sizes) < sum(s.restricted for s in sizes)
    assert sum(s.variables_reduced for s in sizes) < sum(s.variables_full for s in sizes)


def _drive(problem, sym, guards) -> tuple[set[tuple[int, ...]], int]:
    """G ‖ E explored with σ ∈ Σc allowed only where its reduced guard holds; specifications only observe
    (a σ one of them cannot follow is a violation)."""
    comps = problem.components
    plants = len(problem.plants)
    tables = [{(s, a.events[e].name): d for s, e, d in a.transitions} for a in comps]
    alphabets = [set(a.event_names) for a in comps]
    start = tuple(a.initial for a in comps)
    seen, queue, violations = {start}, deque([start]), 0
    while queue:
        q = queue.popleft()
        for ev in problem.events:
            n = ev.name
            if any(n in alphabets[c] and (q[c], n) not in tables[c] for c in range(plants)):
                continue  # the plant does not enable it
            if ev.controllable and not sym._holds(guards[n], list(q)):
                continue
            if any(n in alphabets[c] and (q[c], n) not in tables[c] for c in range(plants, len(comps))):
                violations += 1
                continue
            t = tuple(tables[c][q[c], n] if n in alphabets[c] else q[c] for c in range(len(comps)))
            if t not in seen:
                seen.add(t)
                queue.append(t)
    return seen, violations


def test_driving_the_plant_with_reduced_guards_gives_the_closed_loop():
    cases = [problem() for problem in MODELS.values()] + [random_problem(s, plants=2, specs=2, max_states=6, events=6,
                                                                         tolerance=0.5, cyclic=True)
                                                          for s in range(12)]
    nonempty = 0
    for problem in cases:
        sym = synthesize(problem)
        if sym.empty:
            continue
        guards = reduced_guards(sym)[0]
        reached, violations = _drive(problem, sym, guards)
        assert violations == 0
        assert reached == {tuple(r) for r in sym.state_tuples().tolist()}
        nonempty += 1
    assert nonempty >= 10


def test_cli_reports_guard_sizes(tmp_path, capsys):
    from symsup.io.gen import write_gen
    paths = []
    for a in small_factory().components:
        paths.append(str(tmp_path / f"{a.name}.gen"))
        write_gen(a, paths[-1])
    assert main(["synth", "--plant", *paths[:2], "--spec", *paths[2:], "--reduce", "--json", "-q"]) == 0
    out = json.loads(capsys.readouterr().out)
    sizes = reduced_guards(synthesize(small_factory()))[1]
    assert out["guard_nodes"] == summary(sizes, 0.0)["guard_nodes"]
    assert out["guard_nodes"]["reduced"] < out["guard_nodes"]["full"]
    assert main(["synth", "--plant", *paths[:2], "--spec", *paths[2:], "--reduce", "--json", "-q",
                 "--method", "explicit"]) == 0
    assert "guard_nodes" not in json.loads(capsys.readouterr().out)


def test_explicit_supervisor_refused():
    from symsup.errors import SymsupError
    with pytest.raises(SymsupError, match="symbolic"):
        reduced_guards(synthesize(small_factory(), method="explicit"))
