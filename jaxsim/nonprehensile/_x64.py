"""Run a function with 64-bit JAX arithmetic without touching the global config."""

from __future__ import annotations

import functools
from typing import TypeVar
from collections.abc import Callable

import jax

F = TypeVar("F", bound=Callable)


def x64(fn: F) -> F:
    """Decorator: evaluate ``fn`` inside ``jax.enable_x64(True)`` (local, thread-safe context)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with jax.enable_x64(True):
            return fn(*args, **kwargs)

    return wrapper  # type: ignore[return-value]
