import pytest

from jaxsim.manipulation.env import ManipulationEnv


@pytest.fixture(scope="session")
def env():
    return ManipulationEnv()


@pytest.fixture(scope="session")
def loop():
    """The bundled four-agent problem, the fingers scenario under its supervisor (tables compiled afresh, not
    from the user cache) and the scripted policy (with the closed-loop guide)."""
    from jaxsim.manipulation.scenario import Fingers, compile_tables
    from symsup import synthesize
    from symsup.examples.bundled import load_manipulation4

    problem = load_manipulation4()
    fingers = Fingers(problem, *compile_tables(synthesize(problem)))
    return problem, fingers, fingers.policy()
