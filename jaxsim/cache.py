"""The user cache: synthesized supervisors compiled to tables, closed-loop guides, XLA's compiled programs.

``cache_dir()`` is ``$SYMSUP_CACHE_DIR`` if set (empty: no caching), else ``$XDG_CACHE_HOME/symsup`` (default
``~/.cache/symsup``). Entries are pickles named by a digest of what they were computed from (include
:func:`source_digest` of the code that computes them), written atomically; an unreadable entry is computed
anew.
"""
from __future__ import annotations

import functools
import hashlib
import importlib
import os
import pickle
from typing import Any, Callable

CACHE_ENV = "SYMSUP_CACHE_DIR"
"""Environment variable naming the cache folder (empty: no caching)."""


def cache_dir() -> str | None:
    """The cache folder (module docstring), or None when caching is off."""
    if CACHE_ENV in os.environ:
        return os.environ[CACHE_ENV] or None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "symsup")


def enable_compilation_cache(path: str | None) -> None:
    """Use XLA's persistent compilation cache in ``path`` (nothing when None)."""
    if path:
        import jax

        os.makedirs(path, exist_ok=True)
        jax.config.update("jax_compilation_cache_dir", path)
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)


@functools.lru_cache(maxsize=None)
def source_digest(*packages: str) -> str:
    """A digest of the Python sources of ``packages`` (installed or checked out): a cache entry computed by
    other code is not reused."""
    h = hashlib.sha256()
    for name in packages:
        root = os.path.dirname(importlib.import_module(name).__file__ or "")
        for dirpath, dirnames, filenames in sorted(os.walk(root)):
            dirnames.sort()
            for f in sorted(filenames):
                if f.endswith(".py"):
                    with open(os.path.join(dirpath, f), "rb") as fh:
                        h.update(f.encode() + b"\0" + fh.read())
    return h.hexdigest()


def cached(kind: str, key: str, compute: Callable[[], Any], folder: str | None = None) -> Any:
    """``compute()``, kept in ``folder/kind/`` (default :func:`cache_dir`) under the digest of ``key``."""
    folder = cache_dir() if folder is None else folder or None
    if not folder:
        return compute()
    path = os.path.join(folder, kind, hashlib.sha256(key.encode()).hexdigest()[:32] + ".pkl")
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
        pass
    value = compute()
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except OSError:
        pass  # a cache that cannot be written only costs time
    return value
