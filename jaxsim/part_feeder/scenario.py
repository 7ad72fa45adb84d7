"""The ``part_feeder`` scenario (``part_feeder(fences=2)``; the registry's ``jaxsim.make("part_feeder")``): a belt
carries a part past N hinged fences that stop it, let the belt turn it face-flush, sweep it round and let it
pass (the seed's active part feeders).

The DES model is :func:`symsup.examples.part_feeder.part_feeder_problem` (plants: fences, their holds, the part;
specifications AHEAD_k, RELEASE_k, SWEEP_k); its supervisor is synthesized on first use and cached
(:func:`jaxsim.cache.cached`), or given (any :class:`~symsup.supervisor.Supervisor` of the model). The
environment is :class:`jaxsim.part_feeder.env.Env`.
"""
from __future__ import annotations

from typing import Any

import jax

from jaxsim import des
from jaxsim.manipulation.policy import ScriptedPolicy
from jaxsim.manipulation.scenario import GUIDE_MAX_STATES
from jaxsim.part_feeder import env as fenv
from jaxsim.part_feeder.model import Params
from jaxsim.part_feeder.policy import feeder_policy
from jaxsim.scenarios.base import ScenarioModel, compile_tables, synthesized
from symsup.examples.part_feeder import part_feeder_problem
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor


class PartFeeder(ScenarioModel, fenv.Env):
    """The part-feeder task with its model: ``problem``, ``cif()``, ``components``, ``tables``, ``synthesis``,
    ``policy(epsilon, rate)``."""

    def __init__(self, problem: Problem, comps: des.Components, tables: des.DESTables, synthesis: dict[str, Any],
                 **env_kwargs: Any):
        super().__init__(comps, jax.tree_util.tree_map(jax.numpy.asarray, tables), **env_kwargs)
        self.attach(problem, comps, synthesis)

    def cif(self) -> str:
        """The DES model as CIF text."""
        from symsup.cif.problem import problem_cif
        return problem_cif(self.problem, f"The part-feeder model of jaxsim's part_feeder scenario: a belt and "
                                         f"{self.params.fences} fences.")

    def policy(self, epsilon: float = 0.0, rate: float = 0.1, cache_dir: str | None = None,
               guide_max_states: int = GUIDE_MAX_STATES) -> ScriptedPolicy:
        """The scripted policy (:mod:`jaxsim.part_feeder.policy`) over this supervisor's closed loop."""
        return feeder_policy(self.components, self.tables, self.params, cache_dir=cache_dir, epsilon=epsilon,
                             rate=rate, guide=self.synthesis["controlled_states"] <= guide_max_states)


def part_feeder(fences: int = 2, supervisor: Supervisor | None = None, method: str = "symbolic",
                params: Params | None = None, cache: str | None = None, **env_kwargs: Any) -> PartFeeder:
    """The part-feeder environment for ``fences`` (1 … 4) fences (module docstring); ``env_kwargs`` go to
    :class:`jaxsim.part_feeder.env.Env`; ``cache``: the supervisor's cache folder (None: the user cache; "":
    none)."""
    params = Params(fences=fences) if params is None else params
    if params.fences != fences:
        raise ValueError(f"params are for {params.fences} fences, not {fences}")
    problem = part_feeder_problem(fences)
    comps, tables, synthesis = (compile_tables(supervisor) if supervisor is not None
                                else synthesized("part_feeder", problem, method, cache))
    return PartFeeder(problem, comps, tables, synthesis, params=params, **env_kwargs)
