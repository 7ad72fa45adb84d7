"""The ``transport`` scenario (``jaxsim.make("transport", robots=4)``): N planar robots dock on a common object
and push it to a goal.

The DES model is :func:`symsup.examples.transport.transport_problem` (plants: the robots, the team, the goal,
proximity and heading levels; specifications QUORUM, STILL, NEAR_STOP, SLIP_STOP); its supervisor is synthesized
on first use and cached (:func:`jaxsim.cache.cached`), or given (any :class:`~symsup.supervisor.Supervisor` of
the model). The environment is :class:`jaxsim.transport.env.Env`.
"""
from __future__ import annotations

from typing import Any

import jax

from jaxsim import des
from jaxsim.manipulation.scenario import GUIDE_MAX_STATES
from jaxsim.scenarios.base import ScenarioModel, compile_tables, synthesized
from jaxsim.transport import env as tenv
from jaxsim.transport.model import Params
from jaxsim.transport.policy import TransportPolicy, transport_policy
from symsup.examples.transport import transport_problem
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor


class Transport(ScenarioModel, tenv.Env):
    """The transport task with its model: ``problem``, ``cif()``, ``components``, ``tables``, ``synthesis``,
    ``policy(epsilon, rate)``."""

    def __init__(self, problem: Problem, comps: des.Components, tables: des.DESTables, synthesis: dict[str, Any],
                 **env_kwargs: Any):
        super().__init__(comps, jax.tree_util.tree_map(jax.numpy.asarray, tables), **env_kwargs)
        self.attach(problem, comps, synthesis)

    def cif(self) -> str:
        """The DES model as CIF text."""
        from symsup.cif.problem import problem_cif
        return problem_cif(self.problem, f"The transport model of jaxsim's transport scenario: "
                                         f"{self.params.robots} robots push an object to its goal.")

    def policy(self, epsilon: float = 0.0, rate: float = 0.1, cache_dir: str | None = None,
               guide_max_states: int = GUIDE_MAX_STATES) -> TransportPolicy:
        """The scripted policy (:mod:`jaxsim.transport.policy`) over this supervisor's closed loop."""
        return transport_policy(self.components, self.tables, self.params, cache_dir=cache_dir, epsilon=epsilon,
                                rate=rate, guide=self.synthesis["controlled_states"] <= guide_max_states)


def transport(robots: int = 4, supervisor: Supervisor | None = None, method: str = "symbolic",
              params: Params | None = None, cache: str | None = None, quorum: int | None = None,
              **env_kwargs: Any) -> Transport:
    """The transport environment for ``robots`` (3 … 6) robots and quorum k (None: ⌊N/2⌋ + 1; module
    docstring); ``env_kwargs`` go to :class:`jaxsim.transport.env.Env`; ``cache``: the supervisor's cache folder
    (None: the user cache; "": none)."""
    params = Params(robots=robots) if params is None else params
    if params.robots != robots:
        raise ValueError(f"params are for {params.robots} robots, not {robots}")
    problem = transport_problem(robots, quorum)
    comps, tables, synthesis = (compile_tables(supervisor) if supervisor is not None
                                else synthesized("transport", problem, method, cache))
    return Transport(problem, comps, tables, synthesis, params=params, **env_kwargs)
