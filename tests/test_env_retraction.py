"""The retraction environments: Gymnasium and SB3 conformance, exactness against the simulator, vector semantics.

The shared ``check_*`` helpers are in ``env_checks.py``.
"""

import math
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from env_checks import (
    check_checkers,
    check_clipping,
    check_disabled_mode,
    check_frames,
    check_non_finite_action,
    check_pickle,
    check_seeded_runs,
    check_vector_equals_singles,
    run_inputs,
)
from gymnasium.vector import AutoresetMode
from hypothesis import given, settings
from hypothesis import strategies as hs

import gear_env.envs
from gear_env import presets, simulate
from gear_env.envs import RetractionEnv, RetractionVectorEnv
from gear_env.envs.retraction import INFO_KEYS, TRACKING_BAND, RetractionInServiceEnv

gear_env.envs.register_envs()
settings.register_profile("env", deadline=None, max_examples=20, derandomize=True)

ENV_ID = "gear_env/Retraction-v0"
BASE = presets.F15_RETRACTION
RANDOM = {
    "pitch_attitude_range": (0.0, 0.3),
    "load_factor_range": (0.8, 2.0),
    "airspeed_range": (40.0, 100.0),
    "hinge_friction_scale_range": (0.5, 2.0),
    "supply_pressure_range": (1.8e7, 2.2e7),
}
SCENARIOS = [pytest.param({}, id="default"), pytest.param(RANDOM, id="randomized")]
# A short swing, so that episodes terminate at the up-lock within a few hundred steps.
SHORT = replace(BASE, geometry=replace(BASE.geometry, up_lock_angle=0.15))
# The tests that only differ by the class run on both versions (Retraction-v1's own are in test_env_retraction_v1.py).
VERSIONS = [pytest.param(RetractionEnv, id="v0"), pytest.param(RetractionInServiceEnv, id="v1")]


# Tests --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_gymnasium_and_sb3_checkers(scenario):
    check_checkers(ENV_ID, scenario)


def test_registered_make_and_make_vec():
    env = gym.make(ENV_ID)
    assert env.spec.max_episode_steps == 1200
    assert isinstance(env.unwrapped, RetractionEnv)
    envs = gym.make_vec(ENV_ID, num_envs=3, load_factor_range=(1.0, 2.0))
    assert isinstance(envs.unwrapped, RetractionVectorEnv)
    assert envs.unwrapped.max_episode_steps == 1200
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP


def test_seeded_runs_are_identical():
    check_seeded_runs(RetractionEnv, RANDOM)


def test_pickle_mid_episode_continues_identically():
    check_pickle(RetractionEnv, RANDOM)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises_and_changes_nothing(bad):
    check_non_finite_action(RetractionEnv, RetractionVectorEnv, RANDOM, bad)


@pytest.mark.parametrize("env_class", VERSIONS)
def test_out_of_range_actions_are_clipped(env_class):
    results = check_clipping(env_class)
    assert results[1.0][0][4] > 0.0 > results[-1.0][0][4]  # load pressure follows the servo's sign


@pytest.mark.parametrize(
    ("options", "key"),
    [
        ({"mass": 1.0}, "mass"),
        ({"load_factor": math.nan}, "load_factor"),
        ({"load_factor": 20.0}, "load_factor"),
        ({"pitch_attitude": 2.0}, "pitch_attitude"),
        ({"airspeed": -1.0}, "airspeed"),
        ({"hinge_friction_scale": -0.5}, "hinge_friction_scale"),
        ({"supply_pressure": 1.0e5}, "supply_pressure"),  # below the relief band
        ({"airspeed": True}, "airspeed"),
        ({"airspeed": "80"}, "airspeed"),
    ],
)
@pytest.mark.parametrize("env_class", VERSIONS)
def test_invalid_options_raise_naming_the_key(env_class, options, key):
    env = env_class()
    env.reset(seed=1)
    for _ in range(5):
        env.step(np.array([0.8]))
    before = {name: np.copy(value) for name, value in vars(env.core).items() if isinstance(value, np.ndarray)}
    with pytest.raises(ValueError, match=key):
        env.reset(seed=0, options=options)
    for name, value in before.items():  # a rejected reset leaves the environment as it was
        np.testing.assert_array_equal(getattr(env.core, name), value, err_msg=name)


def test_valid_options_pin_the_episode():
    env = RetractionEnv(**RANDOM)
    pins = {"pitch_attitude": 0.1, "load_factor": 1.5, "airspeed": 50.0, "hinge_friction_scale": 2.0}
    _, info = env.reset(seed=0, options=pins | {"supply_pressure": 1.9e7})
    config = env.core.configs[0]
    assert (config.loads.pitch_attitude, config.loads.load_factor, config.loads.airspeed) == (0.1, 1.5, 50.0)
    assert config.loads.hinge_coulomb == 2.0 * BASE.loads.hinge_coulomb
    assert config.actuator.supply_pressure == 1.9e7
    # The path is the episode's: the constant-velocity force under these loads.
    assert info["reference_force"] == pytest.approx(
        float(simulate.retraction(config, "constant_velocity").series["actuator_force"][0])
    )
    env.reset()
    assert env.core.configs[0].loads.load_factor != 1.5  # a pin lasts one episode


def test_invalid_constructor_arguments():
    with pytest.raises(ValueError, match="load_factor_range"):
        RetractionEnv(load_factor_range=(2.0, 1.0))
    with pytest.raises(ValueError, match="load_factor_range"):
        RetractionEnv(load_factor_range=(1.0, 12.0))  # beyond the config's limit at a corner
    with pytest.raises(ValueError, match="airspeed_range"):
        RetractionEnv(airspeed_range=(0.0, math.nan))
    with pytest.raises(ValueError, match="peak_penalty"):
        RetractionEnv(peak_penalty=-1.0)
    with pytest.raises(ValueError, match="config"):
        RetractionEnv(config=presets.F15_DROP_TEST)


@pytest.mark.parametrize("case", ["full", "varying", "turbulent-heavy"])
def test_episode_reproduces_simulate_retraction(case):
    config = BASE
    if case == "full":
        command = lambda t: 1.0  # noqa: E731
    elif case == "varying":
        command = lambda t: 0.6 + 0.5 * math.sin(1.3 * t)  # noqa: E731  (exceeds 1: clipped alike)
    else:
        loads = replace(BASE.loads, load_factor=2.0, pitch_attitude=0.25)
        config = replace(BASE, loads=loads, actuator=replace(BASE.actuator, model="turbulent"))
        command = lambda t: 0.9  # noqa: E731
    env = gym.make(ENV_ID, config=config)
    _, info0 = env.reset(seed=0)
    dt = config.time_step
    rewards, info, terminated = run_inputs(env, [command(k * dt + 0.5 * dt) for k in range(1200)])
    steps = len(rewards)
    reference = simulate.retraction(replace(config, duration=steps * dt), command=command)
    core = env.unwrapped.core
    series = core.trajectory[: steps + 1, 0]
    np.testing.assert_allclose(series[:, 0], reference.series["angle"], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(series[:, 2], reference.series["actuator_force"], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(series[:, 4], reference.series["load_pressure"], rtol=1e-12, atol=1e-6)
    got, expected = info["metrics"], reference.metrics
    assert terminated == expected["reached_uplock"]
    for name in ("retraction_time", "peak_actuator_force", "final_angle", "retraction_work", "peak_pressure"):
        assert got[name] == pytest.approx(expected[name], rel=1e-12, nan_ok=True), name
    assert set(INFO_KEYS) <= info.keys() and set(INFO_KEYS) == info0.keys()
    # The reward is the documented sum: tracking, peak-load excess above the limit, time-graded bonus.
    f0 = core.scales[3]
    error = (series[1:, 2] - series[1:, 3]) / (TRACKING_BAND * f0)
    tracking = -np.sum(error**2) * dt / config.nominal_time
    limit = 1.1 * np.abs(core.ref_force[0]).max()
    excess = -5.0 * max(0.0, np.abs(series[:, 2]).max() - max(limit, abs(series[0, 2]))) / f0
    late = (got["retraction_time"] if terminated else math.inf) - config.nominal_time
    bonus = 0.0 if not terminated else min(1.0, max(0.0, 1.0 - (steps * dt - config.nominal_time) / 5.0))
    assert rewards.sum() == pytest.approx(tracking + excess + bonus, rel=1e-9, abs=1e-12)
    assert (case == "full") == (terminated and late < 0)
    assert got["force_rms_error"] == pytest.approx(np.sqrt(np.mean((series[:, 2] - series[:, 3]) ** 2)))


def test_peak_penalty_charges_the_excess_once():
    env = RetractionEnv(peak_limit=0.5, tracking_weight=0.0, uplock_bonus=0.0)
    env.reset(seed=0)
    rewards, info, terminated = run_inputs(env, [1.0] * 1200)
    assert terminated
    f0 = env.core.scales[3]
    limit = 0.5 * np.abs(env.core.ref_force[0]).max()
    assert rewards.sum() == pytest.approx(-5.0 * (info["metrics"]["peak_actuator_force"] - limit) / f0, rel=1e-12)
    assert (rewards <= 0.0).all()


@pytest.mark.parametrize("env_class", VERSIONS)
def test_non_finite_state_raises(env_class):
    env = env_class()
    env.reset(seed=0)
    env.core.state[0, 1] = math.nan
    with pytest.raises(FloatingPointError, match="angle_rate=nan"):
        env.step(np.array([0.0]))


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_single_envs_across_autoreset(mode):
    actions = np.random.default_rng(2).uniform(0.3, 1.3, (300, 3, 1))
    scenario = dict(RANDOM, config=SHORT)
    terminations, truncations = check_vector_equals_singles(
        RetractionEnv, RetractionVectorEnv, INFO_KEYS, mode, scenario, 90, 300, actions
    )
    assert terminations >= 3 and truncations >= 1


def test_vector_disabled_mode_requires_reset_mask():
    check_disabled_mode(RetractionVectorEnv)


@settings.get_profile("env")
@given(
    pitch=hs.floats(-0.3, 0.5),
    load_factor=hs.floats(0.0, 4.0),
    airspeed=hs.floats(0.0, 120.0),
    hinge=hs.floats(0.0, 4.0),
    model=hs.sampled_from(["compressible", "turbulent"]),
    pattern=hs.lists(hs.floats(-3.0, 3.0), min_size=1, max_size=20),
    hold=hs.integers(1, 30),
)
def test_random_configs_and_actions_stay_finite_and_in_space(pitch, load_factor, airspeed, hinge, model, pattern, hold):
    loads = replace(
        BASE.loads,
        pitch_attitude=pitch,
        load_factor=load_factor,
        airspeed=airspeed,
        hinge_viscous=BASE.loads.hinge_viscous * hinge,
        hinge_coulomb=BASE.loads.hinge_coulomb * hinge,
    )
    env = RetractionEnv(replace(BASE, loads=loads, actuator=replace(BASE.actuator, model=model)))
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    for step in range(250):
        obs, reward, terminated, truncated, info = env.step(np.array([pattern[(step // hold) % len(pattern)]]))
        assert env.observation_space.contains(obs), obs
        assert math.isfinite(reward)
        assert all(math.isfinite(info[key]) for key in INFO_KEYS)
        if terminated:
            break


def test_rgb_array_frames():
    check_frames(RetractionEnv, RetractionVectorEnv, 1.0, 200, (400, 600, 3))


def test_a_drawn_episode_is_its_knobs_applied_one_by_one():
    # The reset replaces each config group once; the episode is the one the knobs give one at a time.
    core = RetractionEnv(**RANDOM).core
    draws = {"pitch_attitude": 0.1, "load_factor": 1.5, "airspeed": 70.0, "hinge_friction_scale": 1.3}
    draws["supply_pressure"] = 1.9e7
    one_by_one = core.nominal
    for knob, value in draws.items():
        one_by_one = core.with_knob(one_by_one, knob, value)
    assert core._build(draws) == one_by_one != core.nominal
    assert core._build({"airspeed": None}) is core.nominal
    with pytest.raises(ValueError, match="unknown scenario option"):
        core.with_knob(core.nominal, "wind", 1.0)
