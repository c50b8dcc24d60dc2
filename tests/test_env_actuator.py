"""The stand-alone actuator environments: conformance, exactness against the simulator and the closed form."""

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
from gear_env.envs import ActuatorEnv, ActuatorVectorEnv
from gear_env.envs.actuator import INFO_KEYS

gear_env.envs.register_envs()

ENV_ID = "gear_env/Actuator-v0"
BASE = presets.PAPER_ACTUATOR_TEST
MODELS = ("simple", "compressible", "turbulent")
RANDOM = {"amplitude_range": (0.05, 0.15), "reference": "step"}
SCENARIOS = [
    pytest.param({}, id="default"),
    pytest.param(RANDOM, id="randomized-step"),
    pytest.param({"actuator_model": "turbulent", "amplitude_range": (0.02, 0.2)}, id="randomized-turbulent"),
]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_gymnasium_and_sb3_checkers(scenario):
    check_checkers(ENV_ID, scenario)


def test_registered_make_and_make_vec():
    env = gym.make(ENV_ID, actuator_model="simple")
    assert env.spec.max_episode_steps == 931
    assert env.unwrapped.config.actuator.model == "simple"
    assert gym.make(ENV_ID).unwrapped.config.actuator.model == "compressible"
    envs = gym.make_vec(ENV_ID, num_envs=3)
    assert isinstance(envs.unwrapped, ActuatorVectorEnv)
    assert envs.unwrapped.max_episode_steps == 931


def test_determinism_pickling_and_clipping():
    check_seeded_runs(ActuatorEnv, RANDOM)
    check_pickle(ActuatorEnv, RANDOM)
    results = check_clipping(ActuatorEnv)
    assert results[1.0][0][1] > 0.0 > results[-1.0][0][1]
    for bad in (math.nan, math.inf, -math.inf):
        check_non_finite_action(ActuatorEnv, ActuatorVectorEnv, RANDOM, bad)


@pytest.mark.parametrize(
    ("options", "key"),
    [({"stroke": 0.1}, "stroke"), ({"amplitude": math.nan}, "amplitude"), ({"amplitude": -0.1}, "amplitude")],
)
def test_invalid_options_raise_naming_the_key(options, key):
    with pytest.raises(ValueError, match=key):
        ActuatorEnv().reset(seed=0, options=options)


def test_invalid_constructor_arguments():
    for kwargs, key in (
        ({"actuator_model": "linear"}, "actuator_model"),
        ({"reference": "ramp"}, "reference"),
        ({"amplitude_range": (-0.1, 0.1)}, "amplitude_range"),
        ({"amplitude": 0.0}, "amplitude"),
        ({"action_rate_penalty": math.inf}, "action_rate_penalty"),
    ):
        with pytest.raises(ValueError, match=key):
            ActuatorEnv(**kwargs)


def test_amplitude_pin_and_step_reference():
    env = ActuatorEnv(**RANDOM)
    _, info = env.reset(seed=0, options={"amplitude": 0.12})
    assert info["reference"] == 0.0  # the step comes at t = 0⁺
    _, _, _, _, info = env.step(np.array([0.0]))
    assert info["reference"] == 0.12
    env.reset()
    env.step(np.array([0.0]))
    assert 0.05 <= env.core.sensed[0, 4] <= 0.15 and env.core.sensed[0, 4] != 0.12


@pytest.mark.parametrize("model", MODELS)
def test_episode_reproduces_simulate_actuator_test(model):
    reference = simulate.actuator_test(BASE, model=model)
    env = gym.make(ENV_ID, actuator_model=model)
    env.reset(seed=0)
    held = reference.series["held_input"]
    rewards, info, _ = run_inputs(env, held[:-1])
    assert len(rewards) == 931 and "metrics" in info
    core = env.unwrapped.core
    series = core.trajectory[:932, 0]
    np.testing.assert_allclose(series[:, 0], reference.series["displacement"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(series[:, 2], reference.series["load_pressure"], rtol=1e-12, atol=1e-9)
    if model != "simple":
        np.testing.assert_allclose(core.state[0, 1], reference.series["velocity"][-1], rtol=1e-12)
    got = info["metrics"]
    assert got["peak_pressure"] == pytest.approx(reference.metrics["peak_pressure"], rel=1e-12)
    assert got["peak_displacement"] == pytest.approx(reference.metrics["peak_displacement"], rel=1e-12)
    assert got["final_displacement"] == pytest.approx(reference.metrics["final_displacement"], rel=1e-12)
    # The default reference is the simple model's response to this input: that model tracks it exactly.
    error = series[:, 1] - series[:, 0]
    assert got["rms_error"] == pytest.approx(np.sqrt(np.mean(error**2)), rel=1e-12)
    if model == "simple":
        assert got["rms_error"] < 1e-15
    else:
        assert got["rms_error"] > 0.01  # open loop, the compressible load overshoots and leaks back
    change = np.diff(np.concatenate([[0.0], np.clip(held[:-1], -1, 1)])) / 2.0
    dt = core.dt
    expected = -(dt / BASE.duration) * np.sum((error[1:] / core.scales[0]) ** 2 + 0.01 * change**2)
    assert rewards.sum() == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("x", [1.0, 0.37, -0.6])
def test_simple_model_design_point_matches_closed_form(x):
    # The simple model under a constant input: y = (c_x/c_y)·x·t, ẏ = (c_x/c_y)·x, no pressure.
    env = ActuatorEnv(actuator_model="simple")
    env.reset(seed=0)
    gain = BASE.actuator.velocity_gain
    for k in range(1, 201):
        _, _, _, _, info = env.step(np.array([x]))
        assert info["displacement"] == pytest.approx(gain * x * k * env.core.dt, rel=1e-12, abs=1e-15)
        assert info["velocity"] == pytest.approx(gain * x, rel=1e-15)
        assert info["load_pressure"] == 0.0
    assert info["time"] == pytest.approx(200 * BASE.duration / 931, rel=1e-12)


def test_non_finite_state_raises():
    env = ActuatorEnv()
    env.reset(seed=0)
    env.core.state[0, 2] = math.inf
    with pytest.raises(FloatingPointError, match="load_pressure=nan"):
        env.step(np.array([0.0]))


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_single_envs_across_autoreset(mode):
    actions = np.random.default_rng(3).uniform(-1.3, 1.3, (130, 4, 1))
    scenario = {"actuator_model": "turbulent", "amplitude_range": (0.05, 0.15)}
    _, truncations = check_vector_equals_singles(
        ActuatorEnv, ActuatorVectorEnv, INFO_KEYS, mode, scenario, 40, 130, actions
    )
    assert truncations >= 8


def test_vector_disabled_mode_requires_reset_mask():
    check_disabled_mode(ActuatorVectorEnv)


@settings(deadline=None, max_examples=20, derandomize=True)
@given(
    model=hs.sampled_from(MODELS),
    reference=hs.sampled_from(["paper", "step"]),
    amplitude=hs.floats(0.01, 0.3),
    mass=hs.floats(0.1, 10.0),
    load_force=hs.floats(-500.0, 500.0),
    pattern=hs.lists(hs.floats(-3.0, 3.0), min_size=1, max_size=20),
    hold=hs.integers(1, 30),
)
def test_random_configs_and_actions_stay_finite_and_in_space(
    model, reference, amplitude, mass, load_force, pattern, hold
):
    actuator = replace(BASE.actuator, mass=BASE.actuator.mass * mass, load_force=load_force)
    env = ActuatorEnv(replace(BASE, actuator=actuator), actuator_model=model, reference=reference, amplitude=amplitude)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    for step in range(300):
        obs, reward, terminated, truncated, info = env.step(np.array([pattern[(step // hold) % len(pattern)]]))
        assert env.observation_space.contains(obs), obs
        assert math.isfinite(reward) and reward <= 0.0 and not terminated
        assert all(math.isfinite(info[key]) for key in INFO_KEYS)


def test_rgb_array_frames():
    check_frames(ActuatorEnv, ActuatorVectorEnv, 1.0, 100, (200, 480, 3))
