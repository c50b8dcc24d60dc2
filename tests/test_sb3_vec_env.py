"""Stable-Baselines3 trains on the native vector environment through the adapter."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import gear_env  # noqa: F401  (registers the environments)

pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

from agents.vec_env import SB3VecEnv, spawned_seeds  # noqa: E402
from gear_env.registry import VERSIONS  # noqa: E402


def _vec(num_envs=4, mode=AutoresetMode.SAME_STEP, env_id="gear_env/DropTest-v0", **kwargs):
    # A vector entry point takes its arguments as plain keyword arguments.
    return gym.make_vec(env_id, num_envs=num_envs, autoreset_mode=mode, **kwargs)


def test_adapter_refuses_next_step_autoreset():
    with pytest.raises(ValueError, match="SAME_STEP"):
        SB3VecEnv(_vec(mode=AutoresetMode.NEXT_STEP))


@pytest.mark.parametrize("env_id", VERSIONS)
def test_adapter_reports_terminal_observation_and_metrics(env_id):
    venv = SB3VecEnv(_vec(num_envs=3, env_id=env_id, max_episode_steps=40))
    venv.seed(7)
    obs = venv.reset()
    shape = venv.observation_space.shape
    assert obs.shape == (3, *shape)
    for _ in range(40):
        obs, rewards, dones, infos = venv.step(np.zeros((3, 1), dtype=np.float32))
        assert np.all(np.isfinite(obs))
    # The 40-step limit ended every episode on the last step, by truncation (none reaches its end that soon).
    assert dones.all()
    single = gym.make(env_id).unwrapped
    single.reset(seed=0)
    for info in infos:
        assert info["TimeLimit.truncated"]
        assert info["terminal_observation"].shape == shape
        # A single environment's metrics: the same keys, no vector masks.
        assert set(info["metrics"]) == set(single.core.metrics(0))
    # SAME_STEP: the returned observation is already the next episode's first one.
    assert not np.allclose(obs, np.stack([info["terminal_observation"] for info in infos]))


def test_seeding_through_the_adapter_is_reproducible():
    def rollout():
        venv = SB3VecEnv(_vec(num_envs=2, sink_rate_range=(2.0, 3.5)))
        venv.seed(3)
        first = venv.reset()
        return first, venv.step(np.full((2, 1), 0.3, dtype=np.float32))[0]

    for a, b in zip(rollout(), rollout(), strict=True):
        np.testing.assert_array_equal(a, b)


def _first_sink_rates(seed, member_seeds, num_envs=3):
    """The sink rates the members draw first, the run seeded with ``seed``."""
    venv = SB3VecEnv(_vec(num_envs=num_envs, sink_rate_range=(2.0, 3.5)), member_seeds)
    venv.seed(seed)
    venv.reset()
    return [config.drop.sink_rate for config in venv.env.core.configs]


def test_member_seeds_sb3_offsets_and_spawn_makes_every_stream_new():
    # SB3's convention: seed k seeds member i with k + i, so seed 4's members 0-1 are seed 3's members 1-2.
    assert _first_sink_rates(3, "sb3")[1:] == _first_sink_rates(4, "sb3")[:2]
    spawned = _first_sink_rates(3, "spawn")
    single = gym.make("gear_env/DropTest-v0", sink_rate_range=(2.0, 3.5)).unwrapped
    for rate, seed in zip(spawned, spawned_seeds(3, 3), strict=True):
        single.reset(seed=seed)
        assert single.core.configs[0].drop.sink_rate == rate
    # Spawned: no member of seed 4 draws what a member of seed 3 draws.
    assert not set(spawned) & set(_first_sink_rates(4, "spawn"))
    assert min(spawned_seeds(0, 64)) > 10**6 and len(set(spawned_seeds(0, 64) + spawned_seeds(1, 64))) == 128
    with pytest.raises(ValueError, match="member_seeds"):
        SB3VecEnv(_vec(num_envs=2), "zoo")


def test_short_ppo_run_on_the_native_vector_env():
    venv = VecMonitor(SB3VecEnv(_vec(num_envs=8, max_episode_steps=64)))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=128, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=2 * 8 * 64)
    assert model.num_timesteps == 2 * 8 * 64
    # Episodes finished and were recorded by the monitor.
    assert len(model.ep_info_buffer) >= 8
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (8, 1)


def test_member_info_keeps_what_the_masks_mark_and_drops_the_masks():
    from agents.vec_env import _member_info

    info = {
        "time": np.array([0.1, 0.2]),
        "_time": np.array([True, True]),
        "metrics": {"peak": np.array([0.0, 3.0]), "_peak": np.array([False, True])},
        "_metrics": np.array([False, True]),
    }
    assert _member_info(info, 0) == {"time": 0.1}
    assert _member_info(info, 1) == {"time": 0.2, "metrics": {"peak": 3.0}}


def test_attributes_are_the_vector_environment_s_for_the_whole_batch():
    venv = SB3VecEnv(_vec(num_envs=3))
    assert venv.get_attr("num_envs", indices=[0, 2]) == [3, 3]
    venv.set_attr("spec_note", "batch")
    assert venv.get_attr("spec_note") == ["batch"] * 3
    # There is no one member's attribute to set: a subset is refused rather than set on the whole batch.
    with pytest.raises(ValueError, match="for every member"):
        venv.set_attr("spec_note", "one", indices=[1])
    assert venv.get_attr("spec_note", indices=1) == ["batch"]
    venv.close()


def test_a_missing_attribute_raises_as_sb3_s_vec_envs_do():
    venv = SB3VecEnv(_vec(num_envs=2))
    with pytest.raises(AttributeError, match="nonexistent"):
        venv.get_attr("nonexistent")
    assert not venv.has_attr("nonexistent")
    assert venv.has_attr("num_envs")
    venv.close()


def test_reset_options_are_one_dict_for_every_member():
    venv = SB3VecEnv(_vec(num_envs=2, sink_rate_range=(2.0, 3.5)))
    # Equal options for every member (a dict, or a list of equal ones) pin every member alike.
    venv.set_options([{"sink_rate": 2.5}, {"sink_rate": 2.5}])
    venv.reset()
    assert [config.drop.sink_rate for config in venv.env.core.configs] == [2.5, 2.5]
    # Options that differ by member cannot be given to one reset: refused, not all given member 0's.
    venv.set_options([{"sink_rate": 2.5}, {"sink_rate": 3.0}])
    with pytest.raises(ValueError, match=r"members \[1\]"):
        venv.reset()
    venv.close()
