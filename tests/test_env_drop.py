"""The drop-test environments: Gymnasium and SB3 conformance, exactness against the simulator, vector semantics."""

import copy
import math
import pickle
import warnings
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
)
from gymnasium.vector import AutoresetMode
from hypothesis import given, settings
from hypothesis import strategies as hs

import gear_env.envs
from gear_env import presets, simulate
from gear_env.envs import DropTestEnv, DropTestVectorEnv
from gear_env.envs.drop_test import INFO_KEYS

gear_env.envs.register_envs()

BASE = presets.F15_DROP_TEST
RANDOM = {
    "sink_rate_range": (1.8, 3.7),
    "sprung_mass_scale_range": (0.8, 1.2),
    "lift_ratio_range": (0.0, 1.0),
    "friction_coefficient_range": (0.05, 0.2),
    "extended_pressure_scale_range": (0.8, 1.2),
}
SCENARIOS = [pytest.param({}, id="default"), pytest.param(RANDOM, id="randomized")]


def constant_action(config, area):
    """The action that commands ``area``."""
    lo, hi = config.strut.orifice_area_min, config.strut.orifice_area_max
    return np.array([2.0 * (area - lo) / (hi - lo) - 1.0], dtype=np.float64)


def run_episode(env, action, seed=0, options=None):
    obs, info = env.reset(seed=seed, options=options)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps, terminated, info


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_gymnasium_and_sb3_checkers(scenario):
    check_checkers("gear_env/DropTest-v0", scenario)


def test_registered_make_and_make_vec():
    env = gym.make("gear_env/DropTest-v0")
    assert env.spec.max_episode_steps == 1500
    assert isinstance(env.unwrapped, DropTestEnv)
    env = gym.make("gear_env:gear_env/DropTest-v0", sink_rate_range=(2.0, 3.0))
    assert isinstance(env.unwrapped, DropTestEnv)
    envs = gym.make_vec("gear_env/DropTest-v0", num_envs=3)
    assert isinstance(envs.unwrapped, DropTestVectorEnv)
    assert envs.unwrapped.max_episode_steps == 1500
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    gear_env.envs.register_envs()  # idempotent


def test_seeded_runs_are_identical():
    check_seeded_runs(DropTestEnv, RANDOM, steps=200)


def test_pickle_mid_episode_continues_identically():
    check_pickle(DropTestEnv, RANDOM)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises_and_changes_nothing(bad):
    check_non_finite_action(DropTestEnv, DropTestVectorEnv, RANDOM, bad)


def test_out_of_range_actions_are_clipped():
    results = check_clipping(DropTestEnv)
    assert results[1.0][0][5] > results[-1.0][0][5]  # the valve's area follows the action


@pytest.mark.parametrize(
    ("options", "key"),
    [
        ({"mass": 4000.0}, "mass"),
        ({"sink_rate": math.nan}, "sink_rate"),
        ({"sink_rate": -1.0}, "sink_rate"),
        ({"lift_ratio": 1.5}, "lift_ratio"),
        ({"friction_coefficient": math.inf}, "friction_coefficient"),
        ({"sprung_mass": 0.0}, "sprung_mass"),
        ({"extended_pressure": 2.0e7}, "extended_pressure"),  # preload above the static load
        ({"sink_rate": True}, "sink_rate"),
    ],
)
def test_invalid_options_raise_naming_the_key(options, key):
    env = DropTestEnv()
    with pytest.raises(ValueError, match=key):
        env.reset(seed=0, options=options)


def test_valid_options_pin_the_episode():
    env = DropTestEnv(**RANDOM)
    pins = {"sink_rate": 3.0, "sprung_mass": 4000.0, "lift_ratio": 1.0, "friction_coefficient": 0.1}
    env.reset(seed=0, options=pins | {"extended_pressure": 5.2e6})
    config = env.core.configs[0]
    assert (config.drop.sink_rate, config.drop.sprung_mass, config.drop.lift_ratio) == (3.0, 4000.0, 1.0)
    assert (config.strut.friction_coefficient, config.strut.extended_pressure) == (0.1, 5.2e6)
    env.reset()
    assert env.core.configs[0].drop.sink_rate != 3.0  # a pin lasts one episode


def test_invalid_constructor_ranges():
    with pytest.raises(ValueError, match="sink_rate_range"):
        DropTestEnv(sink_rate_range=(3.0, 2.0))
    with pytest.raises(ValueError, match="extended_pressure_scale_range"):
        DropTestEnv(extended_pressure_scale_range=(1.0, 3.0))  # preload passes the static load
    with pytest.raises(ValueError, match="lift_ratio_range"):
        DropTestEnv(lift_ratio_range=(0.0, math.nan))
    for not_numbers in ((False, True), ("2", "3"), "23"):  # float() would have taken them
        with pytest.raises(ValueError, match="sink_rate_range must be None or a"):
            DropTestEnv(sink_rate_range=not_numbers)


@pytest.mark.parametrize(
    "case",
    [
        # (config, constant area): open valve (bottoms and bounces), closed ideal valve, passive orifice
        # with lift equal to the weight (terminates early: settled).
        pytest.param("open", id="open"),
        pytest.param("closed", id="closed-ideal-valve"),
        pytest.param("far", id="far25-passive"),
    ],
)
def test_episode_reproduces_simulate_drop_test(case):
    strut = BASE.strut
    if case == "open":
        config = replace(BASE, strut=replace(strut, orifice_area=strut.orifice_area_max))
        area = strut.orifice_area_max
    elif case == "closed":
        config = replace(BASE, strut=replace(strut, valve_time_constant=0.0))
        area = strut.orifice_area_min
    else:
        config, area = presets.FAR25_LIMIT_DROP, presets.FAR25_LIMIT_DROP.strut.orifice_area
    env = gym.make("gear_env/DropTest-v0", config=config)
    total, steps, terminated, info = run_episode(env, constant_action(config, area))
    assert terminated == (case == "far")
    assert steps == 1500 or terminated
    reference = simulate.drop_test(config, orifice=area, t_end=steps * config.time_step).metrics
    got = info["metrics"]
    assert got.keys() == reference.keys()
    for name, value in reference.items():
        if isinstance(value, bool):
            assert got[name] == value, name
        elif math.isnan(value):
            assert math.isnan(got[name]), name
        else:
            assert got[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
    penalty = 1.0 * got["bottomed"] + 0.5 * got["bounced"]
    assert total == pytest.approx(-got["peak_ground_force_W"] - penalty, rel=1e-12)
    assert (case == "open") == got["bottomed"]


def test_settled_termination_of_passive_far_drop():
    config = presets.FAR25_LIMIT_DROP
    env = gym.make("gear_env/DropTest-v0", config=config)
    _, steps, terminated, info = run_episode(env, constant_action(config, config.strut.orifice_area))
    assert terminated and steps < 1500
    assert info["metrics"]["settling_time"] <= steps * config.time_step - 0.1 + 1e-9
    assert set(INFO_KEYS) <= info.keys()


def test_non_finite_state_raises():
    env = DropTestEnv()
    env.reset(seed=0)
    env.core.state[0, 1] = math.nan
    with pytest.raises(FloatingPointError, match="v1=nan"):
        env.step(np.array([0.0]))


@pytest.mark.parametrize(
    "config",
    [
        replace(BASE, max_substep=1e-300),  # the count overflowed: the state stayed put while time ran
        replace(BASE, strut=replace(BASE.strut, stop_stiffness=1e300)),  # a stiffness rate beyond any count
    ],
    ids=["tiny-substep", "stiff-stop"],
)
def test_a_step_beyond_the_sub_step_cap_raises(config):
    env = DropTestEnv(config)
    env.reset(seed=0)
    with pytest.raises(FloatingPointError, match="sub-steps"):
        for _ in range(400):  # the stop engages within the free fall and the first compression
            env.step(np.array([0.0]))
    with pytest.raises(FloatingPointError, match="sub-steps"):
        simulate.drop_test(config, t_end=0.4)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_single_envs_across_autoreset(mode):
    n, max_steps, steps = 4, 40, 130  # three episodes each
    actions = np.random.default_rng(2).uniform(-1.2, 1.2, (steps, n, 1))
    terminations, truncations = check_vector_equals_singles(
        DropTestEnv, DropTestVectorEnv, INFO_KEYS, mode, RANDOM, max_steps, steps, actions
    )
    assert terminations + truncations >= 2 * n


def test_vector_env_same_seed_as_singles_over_full_episode():
    # The whole first episode of each member, up to its termination or the default truncation at 1500 steps.
    n = 3
    vector = DropTestVectorEnv(n, **RANDOM)
    singles = [DropTestEnv(**RANDOM) for _ in range(n)]
    obs, _ = vector.reset(seed=4)
    assert vector.np_random_seed == 4  # the vector env's own generator, seeded as Gymnasium's vector envs are
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset(seed=4 + i)[0])
    done = np.zeros(n, dtype=bool)
    rng = np.random.default_rng(0)
    while not done.all():
        actions = rng.uniform(-1, 1, (n, 1))
        obs, rewards, terminated, truncated, _ = vector.step(actions)
        for i in np.flatnonzero(~done):
            o, r, t, _, _ = singles[i].step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r and terminated[i] == t
            done[i] = t or truncated[i]
    assert vector.core.steps.max() <= 1500


def test_autoreset_after_truncation_keeps_the_recording_buffer():
    # A truncated member restarts on the next step: it records nothing then, so the buffer, sized for a whole
    # episode, must not double (it did, 0.25 GB to 0.5 GB at N = 4,096, counting the restarting members' steps).
    vector = DropTestVectorEnv(3, replace(BASE, duration=0.05), autoreset_mode=AutoresetMode.NEXT_STEP)
    capacity = vector.core.trajectory.shape[0]
    vector.reset(seed=0)
    truncated = np.zeros(3, dtype=bool)
    for _ in range(vector.max_episode_steps):
        _, _, terminated, truncated, _ = vector.step(np.zeros((3, 1)))
        assert not terminated.any()
    assert truncated.all() and capacity == vector.max_episode_steps + 1
    vector.step(np.zeros((3, 1)))
    vector.step(np.zeros((3, 1)))
    assert vector.core.trajectory.shape[0] == capacity
    np.testing.assert_array_equal(vector.core.steps, 1)


def test_vector_info_values_are_fresh_and_the_shared_masks_read_only():
    vector = DropTestVectorEnv(2)
    vector.reset(seed=0)
    first = vector.step(np.zeros((2, 1)))[4]
    second = vector.step(np.zeros((2, 1)))[4]
    for key in INFO_KEYS:
        assert first[key] is not second[key] and not np.shares_memory(first[key], second[key])
        first[key][0] = -1.0  # a user's own array: writing it changes nothing of the environment's
        assert second[key][0] != -1.0 and vector.core.sensed[0, INFO_KEYS.index(key)] != -1.0
        assert second["_" + key].all() and not second["_" + key].flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            second["_" + key][0] = False
    # A copy keeps them so (NumPy restores the flag on pickle protocol 5 only) and continues as the original.
    twins = pickle.loads(pickle.dumps(vector, protocol=4)), copy.deepcopy(vector)
    expected = vector.step(np.full((2, 1), 0.5))[0]
    for twin in twins:
        obs, _, _, _, info = twin.step(np.full((2, 1), 0.5))
        np.testing.assert_array_equal(obs, expected)
        assert all(not info["_" + key].flags.writeable for key in INFO_KEYS)


def test_vector_disabled_mode_requires_reset_mask():
    vector = check_disabled_mode(DropTestVectorEnv)
    vector.reset(options={"reset_mask": np.array([False, True])})
    vector.step(np.zeros((2, 1)))


settings.register_profile("env", deadline=None, max_examples=25, derandomize=True)


@settings.get_profile("env")
@given(
    sink=hs.floats(0.0, 4.5),
    mass=hs.floats(0.7, 1.3),
    lift=hs.floats(0.0, 1.0),
    friction=hs.floats(0.0, 0.3),
    pressure=hs.floats(0.6, 1.3),
    height=hs.floats(0.0, 0.3),
    pattern=hs.lists(hs.floats(-3.0, 3.0), min_size=1, max_size=20),
    hold=hs.integers(1, 30),
)
def test_random_configs_and_actions_stay_finite_and_in_space(
    sink, mass, lift, friction, pressure, height, pattern, hold
):
    drop = replace(
        BASE.drop, sink_rate=sink, sprung_mass=BASE.drop.sprung_mass * mass, lift_ratio=lift, drop_height=height
    )
    strut = replace(
        BASE.strut, friction_coefficient=friction, extended_pressure=BASE.strut.extended_pressure * pressure
    )
    env = DropTestEnv(replace(BASE, drop=drop, strut=strut))
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    for step in range(300):
        obs, reward, terminated, truncated, info = env.step(np.array([pattern[(step // hold) % len(pattern)]]))
        assert env.observation_space.contains(obs), obs
        assert math.isfinite(reward) and reward <= 0.0
        assert all(math.isfinite(info[key]) for key in INFO_KEYS)
        if terminated:
            break


def test_rgb_array_frames():
    check_frames(DropTestEnv, DropTestVectorEnv, -1.0, 80, (400, 300, 3))


def test_a_rejected_reset_leaves_every_generator_as_it_was():
    # The base classes are every environment's: one id shows it.
    env, twin = DropTestEnv(**RANDOM), DropTestEnv(**RANDOM)
    for e in (env, twin):
        e.reset(seed=0)
    for seed, options in ((None, {"nope": 1}), (7, {"sink_rate": math.nan}), (None, "sink_rate"), (None, [(1, 2)])):
        with pytest.raises(ValueError, match="option"):
            env.reset(seed=seed, options=options)
    np.testing.assert_array_equal(env.reset()[0], twin.reset()[0])
    vector, vector_twin = DropTestVectorEnv(2, **RANDOM), DropTestVectorEnv(2, **RANDOM)
    for v in (vector, vector_twin):
        v.reset(seed=5)
    bad_resets = (
        {"seed": [5, "x"]},
        {"seed": 1.5},
        {"seed": True},
        {"seed": 9, "options": {"reset_mask": np.array([1, 0])}},
        {"seed": 9, "options": {"nope": 1}},
        {"options": "x"},
    )
    for bad in bad_resets:
        with pytest.raises(ValueError, match="seed|option"):
            vector.reset(**bad)
    np.testing.assert_array_equal(vector.reset()[0], vector_twin.reset()[0])
    assert vector.np_random_seed == 5


@pytest.mark.parametrize("action", ["0.5", True, None, 1 + 2j, [True]])
def test_an_action_that_is_not_real_numbers_raises(action):
    env = DropTestEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be real numbers"):
        env.step(action)
    vector = DropTestVectorEnv(2)
    vector.reset(seed=0)
    with pytest.raises(ValueError, match="actions must be real numbers"):
        vector.step([action, action])


@pytest.mark.parametrize("steps", [1.5, "2", True, math.nan, 0])
def test_vector_max_episode_steps_must_be_a_positive_integer(steps):
    with pytest.raises(ValueError, match="max_episode_steps must be a positive integer"):
        DropTestVectorEnv(2, max_episode_steps=steps)


@pytest.mark.parametrize("flag", ["no", "False", 0, 1, None])
def test_record_metrics_must_be_a_bool(flag):
    # A string is truthy: "no" would have recorded, and 0 is not a documented False.
    with pytest.raises(ValueError, match="record_metrics must be True or False"):
        DropTestVectorEnv(2, record_metrics=flag)
    assert DropTestVectorEnv(2, record_metrics=np.bool_(False)).core.trajectory.shape[0] == 0


def test_a_vector_env_of_a_config_of_another_duration_without_its_episode_length_warns():
    # gym.make_vec keeps the registered length (1,500 steps): a 3 s drop was cut at 1.5 s.
    longer = replace(BASE, duration=3.0)
    with pytest.warns(UserWarning, match=r"config.duration is 3.0 s \(3000 steps\), but the episodes end after 1500"):
        gym.make_vec("gear_env/DropTest-v0", num_envs=2, config=longer)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)  # not the v0 id's DeprecationWarning
        gym.make_vec("gear_env/DropTest-v0", num_envs=2, config=longer, max_episode_steps=3000)
        DropTestVectorEnv(2, longer)  # the config's own length
