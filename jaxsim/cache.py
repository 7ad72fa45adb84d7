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
from typing import Any
from collections.abc import Callable

CACHE_ENV = "SYMSUP_CACHE_DIR"
"""Environment variable naming the cache folder (empty: no caching)."""


def cache_dir() -> str | None:
    """The cache folder (module docstring), or None when caching is off."""
    if CACHE_ENV in os.environ:
        return os.environ[CACHE_ENV] or None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "symsup")


@functools.cache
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


# --- compiled programs --------------------------------------------------------------------------------------------

LIBRARIES = ("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy")
"""The libraries whose versions a kept executable was compiled with (part of its key)."""


class Unhashable(TypeError):
    """An object :func:`fingerprint` cannot describe by content (its program is compiled, not kept)."""


def fingerprint(obj: Any) -> str:
    """A digest of ``obj``'s content: what a jitted program bakes in from it when it is static (a pytree's aux
    data, a closure). Arrays by dtype, shape and bytes; containers, dataclasses and plain objects by their type and
    fields (cycles cut), or by what their ``fingerprint_fields()`` returns where they define it (to leave out what
    no program reads, such as caches filled later); functions by module, name, bytecode, constants, defaults and
    closure; jitted functions by what they wrap. Raises :class:`Unhashable` for an object known only by identity
    (a repr with an address)."""
    h = hashlib.sha256()
    _feed(h, obj, {})
    return h.hexdigest()


def _feed(h, obj: Any, seen: dict[int, Any]) -> None:
    import dataclasses
    import enum
    import types
    import weakref

    import numpy as np

    put = lambda *parts: h.update(("\x1f".join(map(str, parts)) + "\x1e").encode())  # noqa: E731
    if obj is None or isinstance(obj, (bool, int, float, complex, str, bytes, np.generic, enum.Enum)):
        put(type(obj).__qualname__, repr(obj))
        return
    if type(obj) is object:                                  # a sentinel: only its identity, nothing baked in
        put("sentinel")
        return
    if isinstance(obj, weakref.ref):
        put("weakref")
        _feed(h, obj(), seen)
        return
    if isinstance(obj, (types.ModuleType, type)):
        put("ref", getattr(obj, "__module__", ""), getattr(obj, "__qualname__", obj.__name__))
        return
    if hasattr(obj, "__array__") and hasattr(obj, "dtype") and hasattr(obj, "shape"):
        a = np.asarray(obj)
        put("array", a.dtype, a.shape)
        if a.dtype == object:
            for x in a.ravel():
                _feed(h, x, seen)
        else:
            h.update(np.ascontiguousarray(a).tobytes())
        return
    if id(obj) in seen:
        put("cycle", type(obj).__qualname__)
        return
    seen[id(obj)] = obj                                     # kept alive: a temporary's id is not reused
    if isinstance(obj, (tuple, list)):
        put(type(obj).__qualname__, len(obj))
        for x in obj:
            _feed(h, x, seen)
    elif isinstance(obj, (set, frozenset)):
        put(type(obj).__qualname__, *sorted(fingerprint(x) for x in obj))
    elif isinstance(obj, dict):
        put("dict", len(obj))
        for k in sorted(obj, key=repr):
            _feed(h, k, seen)
            _feed(h, obj[k], seen)
    elif isinstance(obj, functools.partial):
        put("partial")
        _feed(h, (obj.func, obj.args, obj.keywords), seen)
    elif isinstance(obj, types.MethodType):
        put("method")
        _feed(h, (obj.__func__, obj.__self__), seen)
    elif isinstance(obj, types.FunctionType):
        code = obj.__code__
        put("function", obj.__module__, obj.__qualname__)
        h.update(code.co_code)
        cells = tuple(c.cell_contents for c in obj.__closure__ or ())
        _feed(h, (tuple(c for c in code.co_consts if not isinstance(c, types.CodeType)), obj.__defaults__,
                  obj.__kwdefaults__, cells), seen)
    elif hasattr(obj, "__wrapped__"):                         # jax.jit's and functools.wraps' wrappers
        put("wrapper", type(obj).__qualname__)
        _feed(h, obj.__wrapped__, seen)
    elif callable(getattr(type(obj), "fingerprint_fields", None)):   # the object says what defines it
        put("fields", type(obj).__module__, type(obj).__qualname__)
        _feed(h, obj.fingerprint_fields(), seen)
    elif dataclasses.is_dataclass(obj):
        put("dataclass", type(obj).__module__, type(obj).__qualname__)
        _feed(h, {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}, seen)
    elif hasattr(obj, "__dict__") or hasattr(obj, "__slots__"):
        slots = [s for c in type(obj).__mro__ for s in getattr(c, "__slots__", ()) if hasattr(obj, s)]
        put("object", type(obj).__module__, type(obj).__qualname__)
        _feed(h, {**getattr(obj, "__dict__", {}), **{s: getattr(obj, s) for s in slots}}, seen)
    else:
        text = repr(obj)
        if " at 0x" not in text:
            put("repr", type(obj).__module__, type(obj).__qualname__, text)
            return
        try:                                                 # an extension type that pickles (MuJoCo's MjModel)
            put("pickle", type(obj).__module__, type(obj).__qualname__)
            h.update(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))
        except Exception as e:  # noqa: BLE001
            raise Unhashable(f"cannot describe {type(obj).__qualname__} by content: {text[:80]}") from e


def program_key(name: Any, args: tuple) -> str:
    """What a compiled program depends on: its ``name`` (a description of the jitted function and its settings,
    by content), the static parts of ``args`` (pytree metadata, by content), the leaves' shapes, dtypes and
    shardings, the code of :mod:`jaxsim`, the library versions, XLA's flags and the devices."""
    import jax
    from importlib import metadata

    leaves, tree = jax.tree_util.tree_flatten(args)

    def static(t) -> list:
        kind, aux = t.node_data() if t.num_nodes > 1 or t.num_leaves == 0 else (None, None)
        return [kind, aux, [static(c) for c in t.children()]]

    avals = [(getattr(x, "shape", ()), str(getattr(x, "dtype", type(x).__name__)), getattr(x, "weak_type", None),
              str(getattr(x, "sharding", ""))) for x in leaves]
    versions = []
    for lib in LIBRARIES:
        try:
            versions.append(metadata.version(lib))
        except metadata.PackageNotFoundError:
            versions.append(None)
    return fingerprint((name, static(tree), avals, source_digest("jaxsim"), versions,
                        os.environ.get("XLA_FLAGS", ""), [str(d) for d in jax.devices()]))


def _program_path(name: Any, key_args: tuple, folder: str | None) -> str | None:
    folder = cache_dir() if folder is None else folder or None
    if not folder:
        return None
    try:
        key = program_key(name, key_args)
    except Unhashable:
        return None
    return os.path.join(folder, "programs", key[:32] + ".bin")


def load_program(name: Any, key_args: tuple, args: Any, folder: str | None = None):
    """The executable kept by :func:`keep_program` under ``name`` and ``key_args`` in ``folder`` (default
    :func:`cache_dir`), made callable on arguments shaped as ``args`` (arrays or ``jax.ShapeDtypeStruct``);
    None when there is none (or it cannot be read, or caching is off)."""
    import jax
    from jax.experimental import serialize_executable

    path = _program_path(name, key_args, folder)
    if not path or not os.path.exists(path):
        return None
    try:
        with open(path, "rb") as fh:
            payload, out_tree, ids = pickle.load(fh)
        by_id = {d.id: d for d in jax.devices()}
        return serialize_executable.deserialize_and_load(payload, jax.tree_util.tree_structure((args, {})),
                                                         out_tree, execution_devices=[by_id[i] for i in ids])
    except Exception:  # noqa: BLE001  a stale or unreadable entry: the caller compiles anew
        return None


def keep_program(exe: Any, name: Any, key_args: tuple, folder: str | None = None) -> None:
    """Keep the compiled ``exe`` under :func:`program_key` of ``name`` (what defines the jitted function: a
    description by content, e.g. its module path and settings) and ``key_args`` (the arguments it was compiled
    for, or those that determine them) in ``folder/programs/``, for :func:`load_program` in a later process.
    A program that cannot be kept (static parts :func:`fingerprint` cannot describe, constants baked in, an
    unwritable folder) only costs its compile time again."""
    import io
    import types

    import jax
    from jax.experimental import serialize_executable

    class ModulesByName(pickle.Pickler):                       # pytree metadata may name a module
        def reducer_override(self, obj):
            if isinstance(obj, types.ModuleType):
                return importlib.import_module, (obj.__name__,)
            return NotImplemented

    path = _program_path(name, key_args, folder)
    if not path:
        return
    try:
        payload, _, out_tree = serialize_executable.serialize(exe)
        shardings = jax.tree_util.tree_leaves((exe.input_shardings, exe.output_shardings))
        ids = sorted({d.id for s in shardings for d in s.device_set})       # the devices it runs on, in order
        buf = io.BytesIO()
        ModulesByName(buf, protocol=pickle.HIGHEST_PROTOCOL).dump((payload, out_tree, ids))
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            fh.write(buf.getvalue())
        os.replace(tmp, path)
    except Exception:  # noqa: BLE001
        pass
