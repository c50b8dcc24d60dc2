"""DropTest-v1, the in-service drop: conformance, v0 unchanged underneath, the sensors of MODEL.md 8.6."""

import gymnasium as gym
import numpy as np
import pytest
from env_checks import (
    check_checkers,
    check_clipping,
    check_non_finite_action,
    check_pickle,
    check_seeded_runs,
    check_vector_equals_singles,
)
from gymnasium.vector import AutoresetMode

import gear_env.envs
from gear_env import presets, simulate
from gear_env.envs.drop_test import (
    IN_SERVICE_INFO_KEYS,
    IN_SERVICE_SENSORS,
    DropTestEnv,
    DropTestInServiceEnv,
    DropTestInServiceVectorEnv,
)
from gear_env.envs.sensors import SensorModel

gear_env.envs.register_envs()

ID = "gear_env/DropTest-v1"
#: The in-service randomization of the benchmark's suite, beside v0's.
RANDOM = {
    "sink_rate_range": (2.4, 3.7),
    "lift_ratio_range": (0.0, 1.0),
    "ambient_temperature_range": (233.15, 323.15),
    "oil_deficit_fraction_range": (0.0, 0.05),
    "valve_time_constant_range": (0.0015, 0.004),
    "horizontal_speed_range": (50.0, 80.0),
}
SCENARIOS = [pytest.param({}, id="default"), pytest.param(RANDOM, id="randomized")]
QUIET = {"sensor_noise_scale": 0.0, "sensor_bias_scale": 0.0, "sensor_delay": 0}


def _episode(env, actions, seed=0, options=None):
    obs, info = env.reset(seed=seed, options=options)
    out = {"obs": [obs], "reward": [], "info": [info]}
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array([a]))
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["info"].append(info)
        if terminated or truncated:
            break
    return {k: v if k == "info" else np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_gymnasium_and_sb3_checkers(scenario):
    check_checkers(ID, scenario)


def test_registered_with_the_in_service_preset_beside_an_unchanged_v0():
    env = gym.make(ID)
    assert env.unwrapped.config == presets.F15_IN_SERVICE_DROP
    assert env.observation_space.shape == (9,) and env.spec.max_episode_steps == 1500
    assert gym.make("gear_env/DropTest-v0").observation_space.shape == (8,)
    assert set(IN_SERVICE_INFO_KEYS) <= set(env.reset(seed=0)[1])


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_seeding_pickling_and_bad_actions(scenario):
    check_seeded_runs(DropTestInServiceEnv, scenario)
    check_pickle(DropTestInServiceEnv, scenario)
    check_non_finite_action(DropTestInServiceEnv, DropTestInServiceVectorEnv, scenario, float("nan"))
    check_clipping(DropTestInServiceEnv)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_equals_singles_with_noisy_sensors_across_autoresets(mode):
    actions = np.random.default_rng(4).uniform(-1, 1, (260, 3, 1))
    ends = check_vector_equals_singles(
        DropTestInServiceEnv, DropTestInServiceVectorEnv, IN_SERVICE_INFO_KEYS, mode, RANDOM, 120, 260, actions
    )
    assert sum(ends) >= 3


def test_v1_code_at_v0_defaults_with_ideal_sensors_is_v0():
    """In one run: the v1 environment on the laboratory drop with perfect sensors gives v0's episode exactly."""
    actions = np.random.default_rng(2).uniform(-1, 1, 1500)
    v0 = _episode(DropTestEnv(), actions, seed=3)
    v1 = _episode(DropTestInServiceEnv(config=presets.F15_DROP_TEST, **QUIET), actions, seed=3)
    np.testing.assert_array_equal(v1["obs"][:, :8], v0["obs"])
    np.testing.assert_array_equal(v1["reward"], v0["reward"])
    for got, expected in zip(v1["info"], v0["info"], strict=True):
        assert {k: got[k] for k in expected if k != "metrics"} == {k: v for k, v in expected.items() if k != "metrics"}
    assert v1["info"][-1]["metrics"] == v0["info"][-1]["metrics"]


def test_constant_action_reproduces_the_simulator_in_service():
    config = presets.F15_IN_SERVICE_DROP
    env = DropTestInServiceEnv(**QUIET)
    area = config.strut.orifice_area
    lo, hi = config.strut.orifice_area_min, config.strut.orifice_area_max
    run = _episode(env, [2.0 * (area - lo) / (hi - lo) - 1.0] * 1500)
    steps = len(run["reward"])
    reference = simulate.drop_test(config, orifice=area, t_end=steps * config.time_step).metrics
    got = run["info"][-1]["metrics"]
    assert got.keys() == reference.keys() and "spin_up_time" in got and "peak_drag_force" in got
    for key, value in reference.items():
        assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-12, nan_ok=True), key


def test_sensors_are_late_noisy_and_biased_but_reward_and_metrics_are_true():
    actions = np.random.default_rng(5).uniform(-1, 1, 1500)
    truth = _episode(DropTestInServiceEnv(**QUIET), actions, seed=9)
    late = _episode(DropTestInServiceEnv(sensor_noise_scale=0.0, sensor_bias_scale=0.0), actions, seed=9)
    noisy = _episode(DropTestInServiceEnv(), actions, seed=9)
    # One step late: what the sensors show at step k is the truth of step k - 1 (the first reading held).
    no_peak = [0, 1, 2, 3, 4, 5, 6, 8]
    np.testing.assert_array_equal(late["obs"][1:, no_peak], truth["obs"][:-1, no_peak])
    np.testing.assert_array_equal(late["obs"][0], truth["obs"][0])
    # The true signals drive reward, info and metrics, whatever the sensors show.
    for run in (late, noisy):
        np.testing.assert_array_equal(run["reward"], truth["reward"])
        assert run["info"][-1]["metrics"] == truth["info"][-1]["metrics"]
    # Noise of the documented size on top of a per-episode bias within its width (scaled units).
    error = noisy["obs"][:, no_peak] - late["obs"][:, no_peak]
    inside = np.all((late["obs"][:, no_peak] > -0.4) & (late["obs"][:, no_peak] < 1.4), axis=1)  # away from clipping
    sigma = np.array(IN_SERVICE_SENSORS.noise)[no_peak]
    bias = np.array(IN_SERVICE_SENSORS.bias)[no_peak]
    spread = error[inside].std(axis=0)
    np.testing.assert_allclose(spread[sigma > 0], sigma[sigma > 0], rtol=0.15)
    assert np.all(np.abs(error[inside].mean(axis=0)) <= bias + 4 * sigma / np.sqrt(inside.sum()) + 1e-12)
    # The peak channel is the running maximum of the measured ground force.
    np.testing.assert_array_equal(noisy["obs"][:, 7], np.maximum.accumulate(noisy["obs"][:, 4]))


def test_wheel_speed_channel_is_rim_speed_over_forward_speed():
    config = presets.F15_IN_SERVICE_DROP
    run = _episode(DropTestInServiceEnv(**QUIET), [0.0] * 200)
    speed = np.array([info["wheel_speed"] for info in run["info"]])
    expected = speed * config.tire.rolling_radius / config.drop.horizontal_speed
    np.testing.assert_allclose(run["obs"][:, 8], expected.astype(np.float32), rtol=1e-6, atol=1e-7)
    assert run["obs"][0, 8] == 0.0 and run["obs"][-1, 8] > 0.9  # touches down not rotating, then spins up


def test_in_service_options_and_their_errors():
    env = DropTestInServiceEnv()
    _, info = env.reset(seed=0, options={"ambient_temperature": 233.15, "horizontal_speed": 0.0})
    assert env.core.configs[0].config.drop.ambient_temperature == 233.15
    # Servicing: the charge at full extension follows the day's temperature (MODEL.md 8.3); the strut rests a
    # fraction of a millimetre into its extension stop, 3e-4 of the pressure.
    charged = presets.F15_IN_SERVICE_DROP.strut.extended_pressure * 233.15 / 288.15
    assert info["gas_pressure"] == pytest.approx(charged, rel=1e-3)
    with pytest.raises(ValueError, match="ambient_temperature"):
        env.reset(seed=0, options={"ambient_temperature": -5.0})
    with pytest.raises(ValueError, match="unknown reset option 'colour'"):
        env.reset(seed=0, options={"colour": 1.0})
    with pytest.raises(ValueError, match="sensors must be a SensorModel of 9 channels"):
        DropTestInServiceEnv(sensors=SensorModel.ideal(8))
    with pytest.raises(ValueError, match="noise scale"):
        DropTestInServiceEnv(sensor_noise_scale=-1.0)
    # NumPy's numbers are numbers, as for every other numeric argument.
    scaled = DropTestInServiceEnv(sensor_noise_scale=np.float32(0.5), sensor_bias_scale=np.int64(0)).core.sensors
    assert scaled.noise == tuple(0.5 * s for s in IN_SERVICE_SENSORS.noise) and not any(scaled.bias)
    with pytest.raises(ValueError, match="oil_deficit_fraction_range"):
        DropTestInServiceEnv(oil_deficit_fraction_range=(0.0, 1.5))
    # A delay of the whole episode (1,500 steps) is refused before its delay line is allocated.
    with pytest.raises(ValueError, match=r"sensor_delay must be shorter than the episode \(1500 steps"):
        DropTestInServiceEnv(sensor_delay=10**12)
    with pytest.raises(ValueError, match="sensor_delay must be shorter"):
        DropTestInServiceEnv(sensor_delay=1500)
    assert DropTestInServiceEnv(sensor_delay=1499).core.sensors.delay == 1499


def test_sensor_draws_come_from_the_seed():
    first = _episode(DropTestInServiceEnv(), [0.0] * 30, seed=21)["obs"]
    again = _episode(DropTestInServiceEnv(), [0.0] * 30, seed=21)["obs"]
    other = _episode(DropTestInServiceEnv(), [0.0] * 30, seed=22)["obs"]
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


def test_v1_knob_ranges_randomize_the_plant():
    env = DropTestInServiceEnv(**RANDOM)
    configs = []
    for seed in range(20):
        env.reset(seed=seed)
        configs.append(env.core.configs[0].config)
    temperatures = [c.drop.ambient_temperature for c in configs]
    deficits = [c.strut.oil_deficit / presets.F15_IN_SERVICE_DROP.strut.extended_volume for c in configs]
    assert 233.15 <= min(temperatures) < max(temperatures) <= 323.15
    assert 0.0 <= min(deficits) < max(deficits) <= 0.05
    assert len({c.strut.valve_time_constant for c in configs}) == 20
