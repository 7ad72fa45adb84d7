import pytest

from jaxsim.manipulation.env import ManipulationEnv


@pytest.fixture(scope="session")
def env():
    return ManipulationEnv()


@pytest.fixture(scope="session")
def loop():
    """The bundled four-agent problem, its supervisor's tables and the bridge (with the closed-loop guide)."""
    from jaxsim.des import compile_supervisor, des_components
    from jaxsim.manipulation import rollout
    from symsup import synthesize
    from symsup.examples.bundled import load_manipulation4

    problem = load_manipulation4()
    sup = synthesize(problem)
    comps = des_components(sup.model, sup)
    tables = compile_supervisor(sup, components=comps)
    return problem, tables, rollout.make_bridge(comps, tables)
