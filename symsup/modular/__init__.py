"""Local modular synthesis with a nonconflict check, the module syntheses run in parallel on Dask.

``synthesize_modular(problem, method="symbolic", scheduler=None, workers=None, parallel=True)`` returns a
:class:`ModularResult`, a :class:`~symsup.supervisor.Supervisor` whose Ψ is the conjunction of the local
supervisors' Ψ_j (``docs/modular.md``); ``synthesize_multilevel`` takes its modules from a tree of plant
clusters instead (:mod:`.multilevel`).
"""
from symsup.modular.decompose import Module, modules, subsystems
from symsup.modular.result import ModularResult
from symsup.modular.synthesis import synthesize_modular
from symsup.modular.multilevel import synthesize_multilevel

__all__ = ["synthesize_modular", "synthesize_multilevel", "ModularResult", "Module", "modules", "subsystems"]
