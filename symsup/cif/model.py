"""A loaded CIF model: the merged specification (with the files it was read from) and its flat EFA."""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from collections.abc import Callable
from pathlib import Path

from symsup.cif import ast
from symsup.model.efa import Efa, Expr
from symsup.cif.resolve import load_specification, resolve_with_channels
from symsup.errors import InputError


@dataclass(eq=False)
class CifModel:
    path: Path
    spec: ast.Specification  # the top file, imports spliced in
    files: list[ast.Specification]  # every file read, the top one first
    efa: Efa
    channel_enabling: dict[int, Expr] = field(default_factory=dict)  # see resolve_with_channels

    @property
    def name(self) -> str:
        return self.path.stem


def load(path: str | Path,
         transform: Callable[[ast.Specification], ast.Specification] | None = None) -> CifModel:
    """Parse, resolve and type-check a CIF file (and its imports). Raises InputError on bad or unsupported input.

    ``transform`` rewrites the parsed specification before resolution (e.g. to take automata out)."""
    path = Path(path)
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 12_000))
    try:
        spec, files = load_specification(path)
        if transform is not None:
            spec = transform(spec)
        efa, channels = resolve_with_channels(spec)
    except RecursionError:
        raise InputError("model too deeply nested", str(path)) from None
    finally:
        sys.setrecursionlimit(old)
    if not any(a.kind == "plant" for a in efa.automata):
        raise InputError("unsupported: specification without plant automata", str(path))
    return CifModel(path, spec, files, efa, channels)
