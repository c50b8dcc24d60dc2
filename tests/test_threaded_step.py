"""The threaded compilation of every environment's step kernel gives the serial one's numbers, bit for bit.

A vector environment at the threaded batch size runs each step as one parallel region over chunks of members
(advance, then update); the same environment forced onto the serial kernel must give the same observations,
rewards and flags, through episode ends and the masked autoreset steps after them.
"""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import gear_env  # noqa: F401  (registers the ids)
from gear_env.physics import integrate
from gear_env.registry import VERSIONS

MEMBERS = integrate.THREADED_MIN_BATCH
EPISODE = 15  # short episodes: several truncations and autoreset steps in the run


def _run(env_id, threaded, steps=40):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # a -v0 id's upgrade notice
        envs = gym.make_vec(env_id, num_envs=MEMBERS, max_episode_steps=EPISODE)
    assert envs.unwrapped.core._threaded
    envs.unwrapped.core._threaded = threaded
    rng = np.random.default_rng(0)
    obs, _ = envs.reset(seed=5)
    out, ended = [obs.tobytes()], 0
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = envs.step(rng.uniform(-1.0, 1.0, (MEMBERS, 1)).astype(np.float32))
        out += [obs.tobytes(), reward.tobytes(), terminated.tobytes(), truncated.tobytes()]
        ended += int(np.count_nonzero(terminated | truncated))
    envs.close()
    return out, ended


@pytest.mark.parametrize("env_id", list(VERSIONS))
def test_threaded_step_equals_the_serial_step(env_id):
    threaded, ended = _run(env_id, threaded=True)
    serial, _ = _run(env_id, threaded=False)
    assert ended >= MEMBERS  # the run crossed episode ends, so masked autoreset steps were compared too
    assert threaded == serial
