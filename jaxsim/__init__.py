"""jaxsim: vectorised JAX simulation of discrete-event systems under synthesized supervisors.

The public API, flat and small (Brax's ``envs`` and ``wrappers`` as the model):

* ``make(name, **params)``, ``register``, ``scenarios()`` — the scenario registry (:mod:`jaxsim.scenarios`);
* ``SupervisorWrapper`` — the supervisor as a shield over any scenario (:mod:`jaxsim.shield`);
* ``rollout`` — the closed loop as one jitted ``lax.scan`` (the module: ``jaxsim.rollout.run``, ``compiled``,
  ``programs``: both programs compiled once and kept in the user cache);
* ``compile_supervisor`` — a supervisor's lookup tables (:mod:`jaxsim.des`);
* ``larc_rank``, ``lie_bracket``, ``sussmann_stlc``, ``disk_workspace_radii`` — nonprehensile manipulation
  (:mod:`jaxsim.nonprehensile`).

Names are imported on first use, so ``import jaxsim`` loads neither Brax nor MJX.
"""
from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "make": ("jaxsim.scenarios", "make"),
    "register": ("jaxsim.scenarios", "register"),
    "scenarios": ("jaxsim.scenarios", "names"),
    "SupervisorWrapper": ("jaxsim.shield", "SupervisorWrapper"),
    "rollout": ("jaxsim.rollout", None),
    "compile_supervisor": ("jaxsim.des", "compile_supervisor"),
    "larc_rank": ("jaxsim.nonprehensile.lie", "larc_rank"),
    "lie_bracket": ("jaxsim.nonprehensile.lie", "lie_bracket"),
    "sussmann_stlc": ("jaxsim.nonprehensile.lie", "sussmann_stlc"),
    "disk_workspace_radii": ("jaxsim.nonprehensile.workspace", "disk_workspace_radii"),
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        module, attr = _EXPORTS[name]
        loaded = importlib.import_module(module)
        return loaded if attr is None else getattr(loaded, attr)
    raise AttributeError(f"module 'jaxsim' has no attribute {name!r}")
