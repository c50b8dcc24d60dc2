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


@pytest.fixture(scope="module")
def one_torch_thread():
    """Training tests on one torch thread: two threads on this 2-core machine ran PPO 28 times slower."""
    torch = pytest.importorskip("torch")
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def _kept_agent_registry():
    from baselines.controller import AGENT_LOADERS

    before = dict(AGENT_LOADERS)
    yield
    AGENT_LOADERS.clear()
    AGENT_LOADERS.update(before)


@pytest.fixture
def restore_agent_registry():
    """Agents registered by a test (the benchmark's ``main`` registers the shipped ones) must not leak into other
    modules' benchmark runs."""
    yield from _kept_agent_registry()


@pytest.fixture(scope="module")
def restore_agent_registry_module():
    """:func:`restore_agent_registry` for module-scoped fixtures."""
    yield from _kept_agent_registry()
