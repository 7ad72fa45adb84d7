import pytest

from jaxsim.manipulation.env import ManipulationEnv


@pytest.fixture(scope="session")
def env():
    return ManipulationEnv()
