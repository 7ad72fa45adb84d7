"""The dense form's limit: a table of more than 2^31 codes is refused before anything is tabulated."""
from __future__ import annotations

import numpy as np
import pytest

from jaxsim import des as D
from symsup import synthesize
from symsup.examples.textbook import small_factory_chain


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
