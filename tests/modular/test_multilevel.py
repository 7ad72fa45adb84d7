"""Multilevel synthesis: the DSM tree, specifications at the smallest node holding their plants, and the node
supervisors' conjunction against the monolithic supervisor."""
from __future__ import annotations

import pytest

from symsup.examples.large import factory_network
from symsup.examples.random_models import random_problem, varied_parameters
from symsup.examples.textbook import small_factory, small_factory_chain, transfer_line
from symsup.modular.families import forks_as_specs, two_resources
from symsup.modular.multilevel import dsm, synthesize_multilevel, tree

from helpers import assert_matches_monolithic, assert_witness_replays, psr_problem

SEQ = dict(parallel=False)


def test_dsm_and_tree_of_a_chain():
    p = small_factory_chain(4, 1)
    sub, d, touched = dsm(p)
    assert sub == [0, 1, 2, 3] and d[0, 1] == 2 and d[1, 2] == 2 and d[0, 2] == 0
    root, _ = tree(p)
    assert root.subsystems == frozenset(range(4)) and [p.specs[k].name for k in root.specs] == ["B2", "BR2"]
    assert sorted(len(c.subsystems) for c in root.children) == [2, 2]
    r = synthesize_multilevel(p, **SEQ)
    assert r.method == "multilevel" and r.stats["tree"]["specs"] == ["B2", "BR2"]
    assert [len(m.plants) for m in r.modules] == [2, 2, 2]
    assert r.nonconflicting
    assert_matches_monolithic(p, r)


@pytest.mark.parametrize("make", [small_factory, lambda: small_factory_chain(3, 2), two_resources,
                                  lambda: factory_network(2, 3, 1)], ids=["sf", "chain3", "resources", "network"])
def test_families(make):
    p = make()
    r = synthesize_multilevel(p, **SEQ)
    assert r.nonconflicting
    assert_matches_monolithic(p, r)


@pytest.mark.parametrize("make", [transfer_line, lambda: forks_as_specs(3)], ids=["transfer", "forks"])
def test_conflicting_families(make):
    r = synthesize_multilevel(make(), **SEQ)
    assert not r.nonconflicting
    assert_witness_replays(r)


@pytest.mark.parametrize("seed", range(20))
def test_random(seed):
    for p in (psr_problem(seed), random_problem(seed, **varied_parameters(seed))):
        r = synthesize_multilevel(p, **SEQ)
        if r.nonconflicting:
            assert_matches_monolithic(p, r)
        else:
            assert_witness_replays(r)


def test_cli_multilevel(tmp_path, capsys):
    import json

    from symsup.io.gen import write_gen
    from symsup.modular.cli import run
    p = two_resources()
    for a in p.components:
        write_gen(a, tmp_path / f"{a.name}.gen")
    run([str(tmp_path / "A.gen"), str(tmp_path / "B.gen")], [str(tmp_path / "R1.gen"), str(tmp_path / "R2.gen")],
        "symbolic", None, True, workers=1, multilevel=True)
    s = json.loads(capsys.readouterr().out)
    assert s["method"] == "multilevel" and s["nonconflicting"] and [m["specs"] for m in s["modules"]] == [["R1", "R2"]]
    assert s["tree"]["specs"] == ["R1", "R2"]
