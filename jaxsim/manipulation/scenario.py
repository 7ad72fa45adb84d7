"""The ``fingers`` scenario (``jaxsim.make("fingers", agents=4)``): the seed's multi-finger manipulation task.

The DES model is :func:`symsup.examples.manipulation.manipulation_problem` for the given number of agents
(plants: agents, contact counter, grasp, task; specifications (i)–(iv) of the seed and (v) LIFT_HOLD, which the
physics needs: a finger leaving the grasp in the air drops the object); its supervisor is
synthesized on first use and cached (:func:`jaxsim.cache.cached`, keyed by the model's CIF text, the engine and
the sources of symsup and jaxsim.des), or given (any :class:`~symsup.supervisor.Supervisor` of the model: either
engine, from the ``.gen`` problem or from CIF). The environment is :class:`jaxsim.manipulation.brax_env.Env`.
"""
from __future__ import annotations

from typing import Any

import jax

from jaxsim import des
from jaxsim.manipulation import brax_env
from jaxsim.manipulation.model import Params
from jaxsim.manipulation.policy import ScriptedPolicy, scripted_policy
from jaxsim.scenarios.base import ScenarioModel, compile_tables, synthesized
from symsup.examples.bundled import load_manipulation
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor


GUIDE_MAX_STATES = 1 << 20
"""The largest closed loop the policy's guide lists (N = 4: 277,830 states; N = 5: 2,982,042)."""


class Fingers(ScenarioModel, brax_env.Env):
    """The fingers task with its model: ``problem``, ``cif()``, ``components``, ``tables``, ``synthesis``
    (the supervisor's summary), ``policy(epsilon, rate)`` and ``trace``."""

    trace = staticmethod(brax_env.trace)

    def __init__(self, problem: Problem, comps: des.Components, tables: des.DESTables, synthesis: dict[str, Any],
                 **env_kwargs: Any):
        super().__init__(comps, jax.tree_util.tree_map(jax.numpy.asarray, tables), **env_kwargs)
        self.attach(problem, comps, synthesis)

    def cif(self) -> str:
        """The DES model as CIF text."""
        from symsup.cif.problem import problem_cif
        return problem_cif(self.problem, f"The {self.params.agents}-finger manipulation model of jaxsim's fingers "
                                         "scenario (the seed's and LIFT_HOLD).")

    def policy(self, epsilon: float = 0.0, rate: float = 0.1, cache_dir: str | None = None,
               guide_max_states: int = GUIDE_MAX_STATES) -> ScriptedPolicy:
        """The scripted task policy (:mod:`jaxsim.manipulation.policy`) over this supervisor's closed loop; its
        guide only where the supervisor, and so the closed loop the guide lists, has at most ``guide_max_states``
        states."""
        return scripted_policy(self.components, self.tables, self.params.agents, cache_dir=cache_dir,
                               epsilon=epsilon, rate=rate,
                               guide=self.synthesis["controlled_states"] <= guide_max_states)


def fingers(agents: int = 4, supervisor: Supervisor | None = None, method: str = "symbolic",
            params: Params | None = None, cache: str | None = None, **env_kwargs: Any) -> Fingers:
    """The fingers environment for ``agents`` (3 … 8) fingers (module docstring); ``params`` the scene's
    (default: :class:`Params` for the agents); ``env_kwargs`` go to :class:`brax_env.Env` (``n_frames``, reward
    scales, ``failure_window``). ``supervisor``: one of the same model (any engine, from CIF or ``.gen``).
    ``cache``: the folder the synthesized supervisor is kept in (None: :func:`jaxsim.cache.cache_dir`; "": none)."""
    params = Params(agents=agents) if params is None else params
    if params.agents != agents:
        raise ValueError(f"params are for {params.agents} agents, not {agents}")
    problem = fingers_problem(agents)
    comps, tables, synthesis = (compile_tables(supervisor) if supervisor is not None
                                else synthesized("fingers", problem, method, cache))
    return Fingers(problem, comps, tables, synthesis, params=params, **env_kwargs)


def fingers_problem(agents: int = 4) -> Problem:
    """The scenario's DES model: the seed's problem for ``agents`` agents and (v) LIFT_HOLD."""
    return load_manipulation(agents, lift_hold=True)
