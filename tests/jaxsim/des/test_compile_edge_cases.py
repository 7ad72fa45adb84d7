"""compile_supervisor at its edges: the dense form's 2^31-code limit, an unknown care set, a Ψ that tests no
variable and a model without events."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from jaxsim import des as D
from symsup import reduce, synthesize
from symsup.examples.textbook import small_factory_chain
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def test_dense_form_refuses_2_31_codes(monkeypatch):
    """A dense table numbers the codes of the components Ψ reads in int32: from 2^31 codes on it is refused
    before anything is tabulated (the count is exact, not int64 arithmetic that could wrap), however the sizes
    split."""
    sup = synthesize(small_factory_chain(4, 2), method="explicit")
    t = D.compile_supervisor(sup, form="nodes")

    def tabulate(*args, **kwargs):
        raise AssertionError("tabulated past the limit")
    monkeypatch.setattr("jaxsim.des.tables.evaluate_nodes", tabulate)
    n = len(sup.problem.components)
    read = np.flatnonzero(D.read_sizes(np.full(n, 2, dtype=np.int64), t.psi) > 1)
    assert len(read) >= 2 and len(read) < n  # (the others do not count)
    for total_bits in (31, 32, 70):
        sizes = np.full(n, 1 << 40, dtype=np.int64)
        sizes[read] = 2
        sizes[read[:2]] = 1 << 20, 1 << (total_bits - 20 - (len(read) - 2))
        assert int(np.prod(D.read_sizes(sizes, t.psi).astype(object))) == 1 << total_bits
        with pytest.raises(ValueError) as info:
            D.dense_from_nodes(sizes, t.psi)
        assert str(info.value) == "dense table: more than 2^31 codes; use form='nodes'"


def test_unknown_care_set_names_the_choices():
    sup = synthesize(small_factory_chain(2, 1), method="explicit")
    with pytest.raises(ValueError) as info:
        D.compile_supervisor(sup, care="some")
    assert str(info.value) == "unknown care set 'some' (choose from controlled, all)"


@pytest.mark.parametrize("events", [{}, {"a": True, "u": False}])
def test_psi_without_tests_has_depth_zero(events):
    """No event (no roots), or a plant that its supervisor never restricts (Ψ ≡ 1, every root a terminal):
    both forms compile, and the node table's longest root-to-terminal path has no internal node."""
    edges = [("0", e, "1") for e in events] + [("1", e, "0") for e in events]
    sup = synthesize(Problem([Automaton.build("G", events, edges, "0", ["0", "1"], states=["0", "1"])]),
                     method="explicit")
    assert not sup.disabled_counts()
    nodes = D.compile_supervisor(sup, form="nodes").psi
    assert int(nodes.depth) == 0 and nodes.roots.shape == (len(events),)
    assert D.compile_supervisor(sup, form="dense").psi.words.shape == (1, 0 if not events else 1)


def test_given_components_are_the_ones_compiled():
    """``components=`` (built once, e.g. for several supervisors of one model) is used as given, with or
    without a reduced supervisor: here with every marking cleared, which the model's own components do not."""
    sup = synthesize(small_factory_chain(2, 1), method="explicit")
    built = D.des_components(sup.model, sup)
    unmarked = dataclasses.replace(built, marked=np.zeros_like(built.marked))
    assert built.marked.any()
    for reduced in (None, reduce(sup)):
        own = D.compile_supervisor(sup, reduced=reduced)
        given = D.compile_supervisor(sup, reduced=reduced, components=unmarked)
        assert np.asarray(own.marked)[:len(built.names)].any()
        assert not np.asarray(given.marked)[:len(built.names)].any()
        assert np.array_equal(np.asarray(given.next), np.asarray(own.next))
