import numpy as np
import pytest

from gear_env import presets


@pytest.fixture(scope="session")
def passive_drop():
    """The paper's passive 10 ft/s drop, simulated once for the whole session."""
    from gear_env import simulate

    return simulate.drop_test(presets.F15_DROP_TEST)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
