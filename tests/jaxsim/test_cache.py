"""jaxsim.cache's fingerprint: equal content gives equal digests, any change of what a program could bake in gives
another, objects known only by identity are refused, and an object's ``fingerprint_fields`` is what counts."""
from __future__ import annotations

import dataclasses
import threading

import numpy as np
import pytest

from jaxsim.cache import Unhashable, fingerprint


class Plain:
    def __init__(self, **kw):
        self.__dict__.update(kw)


@dataclasses.dataclass
class Fields:
    a: object
    b: object = 0


class Declared(Plain):
    def fingerprint_fields(self):
        return {k: v for k, v in vars(self).items() if k != "cache"}


def scale(x, k=2.0):
    return k * x


def test_equal_content_equal_digest_whatever_the_identity():
    make = lambda: Plain(a=np.arange(4.0), b={"x": (1, 2.5, "s")}, c=Fields(np.ones(2, np.int32)))  # noqa: E731
    assert fingerprint(make()) == fingerprint(make())
    assert fingerprint([object(), 1]) == fingerprint([object(), 1])          # sentinels: identity only


@pytest.mark.parametrize("other", [
    Plain(a=np.arange(4.0) + [0, 0, 0, 1e-9], b={"x": (1, 2.5, "s")}),        # one array element
    Plain(a=np.arange(4.0).astype(np.float32), b={"x": (1, 2.5, "s")}),      # the dtype
    Plain(a=np.arange(4.0).reshape(2, 2), b={"x": (1, 2.5, "s")}),           # the shape
    Plain(a=np.arange(4.0), b={"x": (1, 2.5, "t")}),                         # a string deep inside
    Plain(a=np.arange(4.0), b={"y": (1, 2.5, "s")}),                         # a key
    Plain(a=np.arange(4.0), b={"x": [1, 2.5, "s"]}),                         # tuple vs list
    Fields(a=np.arange(4.0), b={"x": (1, 2.5, "s")}),                        # the type
])
def test_any_change_changes_the_digest(other):
    assert fingerprint(Plain(a=np.arange(4.0), b={"x": (1, 2.5, "s")})) != fingerprint(other)


def test_siblings_are_told_apart():
    """Objects met one after another are each described (a freed temporary's id is not taken for a cycle)."""
    assert fingerprint([Plain(v=1), Plain(v=2)]) != fingerprint([Plain(v=1), Plain(v=3)])
    assert fingerprint([Fields(1), Fields(2)]) != fingerprint([Fields(1), Fields(3)])


def test_functions_by_code_defaults_and_closure():
    def make(k):
        return lambda x: k * x

    assert fingerprint(make(2.0)) == fingerprint(make(2.0))
    assert fingerprint(make(2.0)) != fingerprint(make(3.0))                  # the closure
    assert fingerprint(scale) != fingerprint(lambda x, k=2.0: k * x + 1)     # the code


def test_cycles_end():
    a = Plain(v=1)
    a.me = a
    b = Plain(v=2)
    b.me = b
    assert fingerprint(a) != fingerprint(b)


def test_fingerprint_fields_leave_out_what_no_program_reads():
    one, two = Declared(p=np.ones(3), cache={}), Declared(p=np.ones(3), cache={"filled": 1})
    assert fingerprint(one) == fingerprint(two)
    assert fingerprint(one) != fingerprint(Declared(p=np.zeros(3), cache={}))


def test_an_object_known_only_by_identity_is_refused():
    with pytest.raises(Unhashable, match="lock"):
        fingerprint(Plain(lock=threading.Lock()))
