"""The module tasks on Dask: a 2-worker LocalCluster on the loopback interface gives the sequential result."""
from __future__ import annotations

import os

import pytest

from symsup.examples.textbook import small_factory_chain
from symsup.explicit.language import equivalent
from symsup.modular import synthesize_modular
from symsup.modular.families import two_resources

try:
    import distributed
except ImportError:  # a declared test dependency: under CI its absence fails the run, elsewhere it skips
    if os.environ.get("SYMSUP_CI"):
        raise
    pytest.skip("distributed is in the test extra (pip install -e .[test])", allow_module_level=True)


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as c:
        yield c


@pytest.mark.parametrize("make", [lambda: small_factory_chain(4, 1), two_resources], ids=["chain4", "conflict"])
def test_dask_equals_sequential(cluster, make):
    problem = make()
    seq = synthesize_modular(problem, parallel=False)
    par = synthesize_modular(problem, scheduler=cluster.scheduler_address)
    assert par.summary()["modules"] == [dict(m, seconds=p["seconds"]) for m, p in
                                        zip(seq.summary()["modules"], par.summary()["modules"])]
    assert (par.nonconflicting, par.witness, par.controlled_states) == \
        (seq.nonconflicting, seq.witness, seq.controlled_states)
    for a, b in zip(seq.local, par.local):
        assert equivalent(a.automaton, b.automaton)
    assert equivalent(seq.to_automaton(), par.to_automaton())


def test_own_local_cluster():
    problem = small_factory_chain(3, 1)
    par = synthesize_modular(problem, workers=2)
    seq = synthesize_modular(problem, workers=1)
    assert par.controlled_states == seq.controlled_states and par.nonconflicting
