"""``gear_env/Retraction-v1``: conformance, exactness against the simulator, the latch's reward and end, vectors.

The shared ``check_*`` helpers are in ``env_checks.py``; the v0 tests that only differ by the class
(reset options, non-finite states, clipping) are parametrized over both versions in ``test_env_retraction.py``.
"""

import math
import pickle
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from env_checks import (
    check_checkers,
    check_disabled_mode,
    check_frames,
    check_non_finite_action,
    check_pickle,
    check_seeded_runs,
    check_vector_equals_singles,
    run_inputs,
)
from gymnasium.vector import AutoresetMode

import gear_env.envs
from gear_env import presets, simulate
from gear_env.envs.retraction import (
    IN_SERVICE_INFO_KEYS,
    INFO_KEYS,
    SETTLE_RATE,
    SETTLE_TIME,
    TRACKING_BAND,
    RetractionEnv,
    RetractionInServiceEnv,
    RetractionInServiceVectorEnv,
)
from gear_env.physics import retraction as rt

gear_env.envs.register_envs()

ENV_ID = "gear_env/Retraction-v1"
BASE = presets.F15_RETRACTION_IN_SERVICE
RANDOM = {
    "pitch_attitude_range": (0.0, 0.3),
    "load_factor_range": (0.8, 2.0),
    "airspeed_range": (40.0, 100.0),
    "hinge_friction_scale_range": (0.5, 2.0),
    "supply_pressure_range": (1.8e7, 2.2e7),
}
SCENARIOS = [pytest.param({}, id="default"), pytest.param(RANDOM, id="randomized")]
# A short swing, so that the hook closes and the leg settles within a few hundred steps.
SHORT = replace(BASE, geometry=replace(BASE.geometry, up_lock_angle=0.15))


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_gymnasium_and_sb3_checkers(scenario):
    check_checkers(ENV_ID, scenario)


def test_registered_make_and_make_vec():
    env = gym.make(ENV_ID)
    assert env.spec.max_episode_steps == 1200
    assert isinstance(env.unwrapped, RetractionInServiceEnv)
    assert env.unwrapped.config == BASE
    assert env.observation_space.shape == (13,)
    envs = gym.make_vec(ENV_ID, num_envs=3, load_factor_range=(1.0, 2.0))
    assert isinstance(envs.unwrapped, RetractionInServiceVectorEnv)
    assert envs.unwrapped.max_episode_steps == 1200


def test_seeded_runs_are_identical():
    check_seeded_runs(RetractionInServiceEnv, RANDOM)


def test_pickle_mid_episode_continues_identically():
    check_pickle(RetractionInServiceEnv, RANDOM)


def test_pickle_after_the_capture_keeps_the_latch():
    """The latch is part of the state: a pickled latched env goes on latched, as the original."""
    env = RetractionInServiceEnv(config=SHORT)
    env.reset(seed=3)
    for _ in range(400):
        *_, info = env.step(np.array([0.3]))
        if info["latched"]:
            break
    assert info["latched"] == 1.0
    twin = pickle.loads(pickle.dumps(env))
    assert twin.core.state[0, rt.LOCK_TIME] > 0.0
    for a in np.linspace(-1.0, 1.0, 40):
        one, two = env.step(np.array([a])), twin.step(np.array([a]))
        np.testing.assert_array_equal(one[0], two[0])
        assert one[1:4] == two[1:4] and one[4]["latched"] == two[4]["latched"] == 1.0
        if one[2]:
            break
    reset_obs, reset_info = env.reset(seed=3)
    assert reset_info["latched"] == 0.0 and env.core.state[0, rt.LOCK_TIME] == 0.0  # reset opens the hook


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises_and_changes_nothing(bad):
    check_non_finite_action(RetractionInServiceEnv, RetractionInServiceVectorEnv, RANDOM, bad)


def test_invalid_constructor_arguments():
    for kwargs, key in (
        ({"lock_penalty": -1.0}, "lock_penalty"),
        ({"lock_penalty": math.nan}, "lock_penalty"),
        ({"lock_torque_limit": 0.0}, "lock_torque_limit"),
        ({"lock_torque_limit": -5.0}, "lock_torque_limit"),
        ({"lock_observation": "yes"}, "lock_observation"),
        ({"config": presets.F15_RETRACTION}, "latch"),  # v0's preset: no hook to end the episode
        ({"config": presets.F15_DROP_TEST}, "config"),
        ({"load_factor_range": (2.0, 1.0)}, "load_factor_range"),
    ):
        with pytest.raises(ValueError, match=key):
            RetractionInServiceEnv(**kwargs)


def test_v0_observation_option():
    """``lock_observation=False`` gives v0's 11 columns, the first 11 of the default's."""
    wide, narrow = RetractionInServiceEnv(), RetractionInServiceEnv(lock_observation=False)
    assert wide.observation_space.shape == (13,) and narrow.observation_space.shape == (11,)
    assert narrow.observation_space == RetractionEnv().observation_space
    a, _ = wide.reset(seed=1)
    b, _ = narrow.reset(seed=1)
    np.testing.assert_array_equal(a[:11], b)
    for _ in range(700):
        a, *_, done, _, info = wide.step(np.array([1.0]))
        b, *_ = narrow.step(np.array([1.0]))
        np.testing.assert_array_equal(a[:11], b)
        if done:
            break
    assert a[11] == 1.0 and a[12] == pytest.approx(info["peak_lock_torque"] / rt.lock_torque_limit(BASE), rel=1e-6)


@pytest.mark.parametrize("case", ["full", "varying", "short-randomized"])
def test_episode_reproduces_simulate_retraction_and_its_reward(case):
    """The env with a command reproduces simulate.retraction (the lock series too); the reward is the documented sum."""
    config = SHORT if case == "short-randomized" else BASE
    if case == "short-randomized":
        config = replace(config, loads=replace(config.loads, load_factor=1.4, pitch_attitude=0.2, airspeed=95.0))
        command = lambda t: 0.35  # noqa: E731
    elif case == "full":
        command = lambda t: 1.0  # noqa: E731
    else:
        command = lambda t: 0.7 + 0.4 * math.sin(1.1 * t)  # noqa: E731
    env = gym.make(ENV_ID, config=config)
    _, info0 = env.reset(seed=0)
    dt = config.time_step
    rewards, info, terminated = run_inputs(env, [command(k * dt + 0.5 * dt) for k in range(1200)])
    steps = len(rewards)
    reference = simulate.retraction(replace(config, duration=steps * dt), command=command)
    core = env.unwrapped.core
    series = core.trajectory[: steps + 1, 0]
    columns = {name: series[:, k] for k, name in enumerate(core.RECORD)}
    ref = reference.series
    np.testing.assert_allclose(columns["angle"], ref["angle"], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(columns["actuator_force"], ref["actuator_force"], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(columns["load_pressure"], ref["load_pressure"], rtol=1e-12, atol=1e-6)
    np.testing.assert_array_equal(columns["latched"] > 0.0, ref["latched"])
    np.testing.assert_allclose(columns["lock_torque"], ref["lock_torque"], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(columns["peak_lock_torque"], ref["peak_lock_torque"], rtol=1e-12, atol=1e-9)
    got, expected = info["metrics"], reference.metrics
    for name in ("retraction_time", "peak_actuator_force", "retraction_work", "peak_lock_torque", "lock_torque_limit"):
        assert got[name] == pytest.approx(expected[name], rel=1e-12, nan_ok=True), name
    assert got["lock_overload"] == expected["lock_overload"]
    assert set(IN_SERVICE_INFO_KEYS) == info0.keys() and set(IN_SERVICE_INFO_KEYS) <= info.keys()
    assert set(INFO_KEYS) < set(IN_SERVICE_INFO_KEYS)
    # Ended by settling: the hook held a still leg for SETTLE_TIME.
    latched = columns["latched"] > 0.0
    capture = int(np.argmax(latched))
    assert latched.any() and terminated and latched[capture:].all()
    calm = int(round(SETTLE_TIME / dt))
    assert np.all(np.abs(core.state[0, rt.OMEGA]) <= SETTLE_RATE)
    assert steps >= capture + calm
    # The reward: tracking while the hook is open, the peak load, the lock load above its limit, the bonus.
    f0 = core.scales[3]
    open_before = ~latched[:-1]  # the hook's state at the start of each step
    error = (columns["actuator_force"][1:] - columns["reference_force"][1:]) / (TRACKING_BAND * f0)
    tracking = -np.sum(error[open_before] ** 2) * dt / config.nominal_time
    limit = 1.1 * np.abs(core.ref_force[0]).max()
    force = np.abs(columns["actuator_force"])
    excess = -5.0 * max(0.0, force.max() - max(limit, force[0])) / f0
    lock_limit = rt.lock_torque_limit(config)
    lock = -5.0 * max(0.0, columns["peak_lock_torque"].max() - lock_limit) / lock_limit
    bonus = min(1.0, max(0.0, 1.0 - (capture * dt - config.nominal_time) / 5.0))
    assert rewards.sum() == pytest.approx(tracking + excess + lock + bonus, rel=1e-9, abs=1e-12)
    path_error = (columns["actuator_force"] - columns["reference_force"])[: capture + 1]  # the samples to the hook
    assert got["force_rms_error"] == pytest.approx(np.sqrt(np.mean(path_error**2)), rel=1e-12)


def test_lock_penalty_charges_the_excess_once():
    env = RetractionInServiceEnv(lock_torque_limit=1000.0, tracking_weight=0.0, peak_penalty=0.0, uplock_bonus=0.0)
    env.reset(seed=0)
    rewards, info, terminated = run_inputs(env, [1.0] * 1200)
    assert terminated and info["metrics"]["lock_overload"]
    peak = info["peak_lock_torque"]
    assert peak > 5000.0  # full input slams the hook
    assert rewards.sum() == pytest.approx(-5.0 * (peak - 1000.0) / 1000.0, rel=1e-12)
    assert (rewards <= 0.0).all()
    assert info["metrics"]["lock_torque_limit"] == 1000.0


def test_metrics_count_the_overload_from_the_envs_own_limit():
    # The full input's peak (about 10 kN·m) is above the config's limit (5.94 kN·m) but below this env's.
    env = RetractionInServiceEnv(lock_torque_limit=20e3)
    env.reset(seed=0)
    _, info, terminated = run_inputs(env, [1.0] * 1200)
    assert terminated and rt.lock_torque_limit(env.config) < info["peak_lock_torque"] < 20e3
    assert info["metrics"]["lock_torque_limit"] == 20e3 and not info["metrics"]["lock_overload"]


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_single_envs_across_autoreset(mode):
    # Held 30 steps at a time, so that a latched leg can settle (a new action every step keeps it ringing).
    actions = np.repeat(np.random.default_rng(2).uniform(0.6, 1.3, (10, 3, 1)), 30, axis=0)
    actions[:, 0] = 0.3  # too slow for the 120 steps: truncated
    scenario = dict(RANDOM, config=SHORT)
    terminations, truncations = check_vector_equals_singles(
        RetractionInServiceEnv, RetractionInServiceVectorEnv, IN_SERVICE_INFO_KEYS, mode, scenario, 120, 300, actions
    )
    assert terminations >= 3 and truncations >= 1


def test_vector_disabled_mode_requires_reset_mask():
    check_disabled_mode(RetractionInServiceVectorEnv)


def test_rgb_array_frames():
    check_frames(RetractionInServiceEnv, RetractionInServiceVectorEnv, 1.0, 200, (400, 600, 3))
