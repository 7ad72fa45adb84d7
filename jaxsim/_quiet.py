"""``mujoco.mjx`` imported once with its stdout caught (imported for its effect by every module that imports Brax).

Without the optional ``warp`` package, ``mujoco.mjx`` prints "Failed to import warp: ..." and "Failed to import
mujoco_warp: ..." to stdout at import, where a program's results go. Those two lines are dropped; anything else
it prints is passed on to stderr.
"""
from __future__ import annotations

import contextlib
import io
import sys


def import_mujoco_mjx() -> None:
    """Import ``mujoco.mjx`` quietly (module docstring); nothing if it is already imported."""
    if "mujoco.mjx" in sys.modules:
        return
    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):
            import mujoco.mjx  # noqa: F401
    except ImportError:
        pass
    finally:
        rest = [ln for ln in buf.getvalue().splitlines()
                if ln.strip() and not ln.startswith(("Failed to import warp:", "Failed to import mujoco_warp:"))]
        if rest:
            print("\n".join(rest), file=sys.stderr)


import_mujoco_mjx()
