"""Checks every environment's tests share: conformance, seeding, pickling, bad actions, vector semantics."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.wrappers import TimeLimit

from gear_env.registry import VERSIONS


def check_checkers(env_id, scenario):
    """Gymnasium's checker (every warning an error, all render modes) and SB3's on ``env_id`` (its registered
    class, :data:`gear_env.registry.VERSIONS`)."""
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium's notice on making a -v0 once a -v1 is registered ("... is out of date"), not the checker's.
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        check_env(gym.make(env_id, **scenario).unwrapped)
        check_env(gym.make(env_id, render_mode="rgb_array", **scenario).unwrapped)
        sb3_check_env(VERSIONS[env_id].env_class(**scenario), warn=True)


def check_seeded_runs(env_class, scenario, steps=150):
    """Two runs with one seed are identical; another seed differs."""
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, 1))
    runs = []
    for _ in range(2):
        env = env_class(**scenario)
        obs, _ = env.reset(seed=7)
        trace = [obs]
        for a in actions:
            obs, reward, *_ = env.step(a)
            trace += [obs, np.float32(reward)]
        runs.append(np.concatenate([np.ravel(x) for x in trace]))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(env_class(**scenario).reset(seed=8)[0], env_class(**scenario).reset(seed=7)[0])


def check_pickle(env_class, scenario, action=0.3):
    """A pickled environment continues exactly as the original."""
    env = env_class(**scenario)
    env.reset(seed=3)
    for _ in range(50):
        env.step(np.array([action]))
    twin = pickle.loads(pickle.dumps(env))
    for a in np.linspace(-1, 1, 60):
        one, two = env.step(np.array([a])), twin.step(np.array([a]))
        np.testing.assert_array_equal(one[0], two[0])
        assert one[1:4] == two[1:4]


def check_non_finite_action(env_class, vector_class, scenario, bad):
    """A NaN/inf action raises and leaves every array of the core unchanged."""
    env, twin = env_class(**scenario), env_class(**scenario)
    for e in (env, twin):
        e.reset(seed=5)
        for _ in range(30):
            e.step(np.array([0.6]))
    before = {name: np.copy(value) for name, value in vars(env.core).items() if isinstance(value, np.ndarray)}
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([bad], dtype=np.float32))
    for name, value in before.items():
        np.testing.assert_array_equal(getattr(env.core, name), value, err_msg=name)
    one, two = env.step(np.array([-0.4])), twin.step(np.array([-0.4]))
    np.testing.assert_array_equal(one[0], two[0])
    # Two members, and one (whose float action takes the single environment's path).
    for actions in (np.array([[0.0], [bad]]), np.array([[bad]], dtype=np.float32)):
        vector = vector_class(len(actions))
        vector.reset(seed=0)
        state, command = vector.core.state.copy(), vector.core.command.copy()
        with pytest.raises(ValueError, match="finite"):
            vector.step(actions)
        np.testing.assert_array_equal(vector.core.state, state)
        np.testing.assert_array_equal(vector.core.command, command)


def check_clipping(env_class, steps=40):
    """Actions beyond ``[-1, 1]`` act as the bound."""
    results = {}
    for a in (1.0, 7.5, -1.0, -3.0):
        env = env_class()
        env.reset(seed=0)
        for _ in range(steps):
            obs, reward, *_ = env.step(np.array([a]))
        results[a] = (obs, reward, env.core.state.copy())
    for x, y in ((7.5, 1.0), (-3.0, -1.0)):
        np.testing.assert_array_equal(results[x][2], results[y][2])
        np.testing.assert_array_equal(results[x][0], results[y][0])
        assert results[x][1] == results[y][1]
    return results


def _singles(env_class, n, max_steps, mode, scenario):
    return SyncVectorEnv([lambda: TimeLimit(env_class(**scenario), max_steps) for _ in range(n)], autoreset_mode=mode)


def _compare_metrics(got, expected):
    # A single env under TimeLimit reports metrics only where it terminates or reaches its duration.
    if "metrics" in expected:
        shared = expected["_metrics"]
        assert got["_metrics"][shared].all()
        for key, values in expected["metrics"].items():
            if not key.startswith("_"):
                np.testing.assert_allclose(got["metrics"][key][shared], values[shared], rtol=1e-12, err_msg=key)


def _compare_infos(got, expected, info_keys, ended):
    for key in info_keys:
        np.testing.assert_allclose(got[key], expected[key], rtol=1e-12, atol=1e-12, err_msg=key)
        np.testing.assert_array_equal(got["_" + key], expected["_" + key])
    assert ("final_info" in got) == ("final_info" in expected)
    if "final_info" in got:
        np.testing.assert_array_equal(got["_final_info"], expected["_final_info"])
        np.testing.assert_array_equal(got["_final_obs"], expected["_final_obs"])
        for i in np.flatnonzero(got["_final_obs"]):
            np.testing.assert_allclose(got["final_obs"][i], expected["final_obs"][i], rtol=1e-12, atol=1e-7)
        for key in info_keys:
            np.testing.assert_allclose(got["final_info"][key], expected["final_info"][key], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(got["final_info"]["_metrics"], ended)
        _compare_metrics(got["final_info"], expected["final_info"])
    else:
        np.testing.assert_array_equal(got.get("_metrics", np.zeros_like(ended)), ended)
        _compare_metrics(got, expected)


def check_vector_equals_singles(env_class, vector_class, info_keys, mode, scenario, max_steps, steps, actions):
    """The vector env equals ``n`` single envs (same seeds) to 1e-12, across autoresets; returns ends seen.

    Then the same for one member given float32 actions (the vector step's single-member path).
    """
    ends = _check_against_singles(env_class, vector_class, info_keys, mode, scenario, max_steps, steps, actions)
    one = actions[:, :1].astype(np.float32)
    _check_against_singles(env_class, vector_class, info_keys, mode, scenario, max_steps, steps, one)
    return ends


def _check_against_singles(env_class, vector_class, info_keys, mode, scenario, max_steps, steps, actions):
    n = actions.shape[1]
    vector = vector_class(n, max_episode_steps=max_steps, autoreset_mode=mode, **scenario)
    reference = _singles(env_class, n, max_steps, mode, scenario)
    assert vector.metadata["autoreset_mode"] == mode
    assert vector.single_observation_space == reference.single_observation_space
    assert vector.observation_space == reference.observation_space
    assert vector.action_space == reference.action_space
    obs, info = vector.reset(seed=11)
    ref_obs, ref_info = reference.reset(seed=11)
    np.testing.assert_allclose(obs, ref_obs, rtol=1e-12, atol=0)
    _compare_infos(info, ref_info, info_keys, np.zeros(n, dtype=bool))
    terminations = truncations = 0
    for k in range(steps):
        got, expected = vector.step(actions[k]), reference.step(actions[k])
        np.testing.assert_allclose(got[0], expected[0], rtol=1e-12, atol=1e-7)
        np.testing.assert_allclose(got[1], expected[1], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(got[2], expected[2])
        np.testing.assert_array_equal(got[3], expected[3])
        _compare_infos(got[4], expected[4], info_keys, got[2] | got[3])
        assert vector.observation_space.contains(got[0])
        terminations += int(got[2].sum())
        truncations += int(got[3].sum())
    return terminations, truncations


def check_disabled_mode(vector_class):
    """``DISABLED`` autoreset asks for ``reset_mask`` before stepping an ended sub-environment; returns the vector
    env with member 0 reset and member 1 still ended."""
    vector = vector_class(2, max_episode_steps=3, autoreset_mode=AutoresetMode.DISABLED)
    vector.reset(seed=0)
    for _ in range(3):
        *_, truncated, _ = vector.step(np.zeros((2, 1)))
    assert truncated.all()
    with pytest.raises(RuntimeError, match="reset_mask"):
        vector.step(np.zeros((2, 1)))
    _, info = vector.reset(options={"reset_mask": np.array([True, False])})
    assert info["_time"].tolist() == [True, False]
    return vector


def check_frames(env_class, vector_class, action, steps, shape):
    """``rgb_array`` frames are uint8 of ``shape`` and change with the state; ``render`` without a mode warns."""
    env = env_class(render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.shape == shape and first.dtype == np.uint8
    for _ in range(steps):
        env.step(np.array([action]))
    later = env.render()
    assert later.shape == shape
    assert np.count_nonzero(np.any(later != first, axis=-1)) > 100
    with pytest.warns(UserWarning, match="render_mode"):
        assert env_class().render() is None
    vector = vector_class(2, render_mode="rgb_array")
    vector.reset(seed=0)
    frames = vector.render()
    assert len(frames) == 2 and frames[0].shape == shape


def run_inputs(env, inputs):
    """Step ``env`` with ``inputs`` until it ends; returns the per-step rewards and the last info."""
    rewards = []
    for x in inputs:
        obs, reward, terminated, truncated, info = env.step(np.array([x]))
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(rewards), info, terminated
