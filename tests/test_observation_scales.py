"""Each env's ``observation_scales`` is the calibration its kernel uses, and the controllers' one, bit for bit."""

from dataclasses import replace

import numpy as np
import pytest

from gear_env import presets
from gear_env.envs import actuator, drop_test, retraction
from gear_env.simulate.actuator import HALF_SINE_INTEGRAL


def _former_retraction_copy(config):
    # baselines/retraction.py's own copy of the calibration before it called the environment's (1444fa6).
    stroke, force = retraction.episode_path(config)
    angle = config.geometry.up_lock_angle
    return {
        "angle": angle,
        "angle_rate": angle / config.nominal_time,
        "stroke": float(stroke[-1]),
        "force": float(np.abs(force).max()),
        "pressure": config.actuator.supply_pressure,
        "time": config.nominal_time,
    }


def _former_actuator_copy(config, amplitude=None):
    # baselines/actuator.py's own copy (1444fa6).
    a = config.actuator
    return {
        "amplitude": a.velocity_gain * HALF_SINE_INTEGRAL if amplitude is None else amplitude,
        "velocity": a.velocity_gain,
        "pressure": a.supply_pressure,
        "time": config.duration,
    }


RETRACTIONS = [
    presets.F15_RETRACTION,
    replace(presets.F15_RETRACTION, nominal_time=5.0),
    replace(presets.F15_RETRACTION, loads=replace(presets.F15_RETRACTION.loads, load_factor=1.5)),
]
ACTUATOR_TESTS = [presets.PAPER_ACTUATOR_TEST, replace(presets.PAPER_ACTUATOR_TEST, duration=10.0)]


@pytest.mark.parametrize("config", RETRACTIONS)
def test_retraction_scales_are_the_former_baselines_copy(config):
    expected = _former_retraction_copy(config)
    got = retraction.observation_scales(config)
    assert list(got) == list(expected)
    assert all(got[key] == expected[key] for key in expected)  # exact: the same expressions


@pytest.mark.parametrize("config", ACTUATOR_TESTS)
@pytest.mark.parametrize("amplitude", [None, 0.1])
def test_actuator_scales_are_the_former_baselines_copy(config, amplitude):
    expected = _former_actuator_copy(config, amplitude)
    got = actuator.observation_scales(config, amplitude)
    assert list(got) == list(expected)
    assert all(got[key] == expected[key] for key in expected)


@pytest.mark.parametrize("config", RETRACTIONS)
def test_retraction_kernel_uses_the_scales(config):
    scales = retraction.observation_scales(config)
    core = retraction.RetractionSimulator(1, config, record=False)
    keys = ("angle", "angle_rate", "stroke", "force", "pressure", "time")
    assert core.scales[: len(keys)].tolist() == [scales[key] for key in keys]


@pytest.mark.parametrize("amplitude_range", [None, (0.05, 0.15)])
def test_actuator_kernel_uses_the_scales(amplitude_range):
    config = presets.PAPER_ACTUATOR_TEST
    top = None if amplitude_range is None else amplitude_range[1]
    scales = actuator.observation_scales(config, top)
    core = actuator.ActuatorSimulator(1, config, amplitude_range=amplitude_range, record=False)
    keys = ("amplitude", "velocity", "pressure", "time")
    assert core.scales[: len(keys)].tolist() == [scales[key] for key in keys]


def test_drop_test_kernel_uses_the_scales():
    config = presets.F15_DROP_TEST
    scales = drop_test.observation_scales(config, (1.0, 4.0))
    core = drop_test.DropTestSimulator(1, config, sink_rate_range=(1.0, 4.0), record=False)
    assert core.scales[:3].tolist() == [scales["stroke_rate"], scales["gas_pressure"], scales["force"]]


@pytest.mark.parametrize("name", ["retraction", "actuator"])
def test_baselines_read_the_environment_s_calibration(name):
    # While baselines keeps a deprecated observation_scales, it must be the environment's, not a copy.
    pytest.importorskip("control")
    baselines = pytest.importorskip(f"baselines.{name}")
    assert hasattr(baselines, "observation_scales"), "the deprecated alias is gone: delete this test with it"
    env_module = {"retraction": retraction, "actuator": actuator}[name]
    config = {"retraction": presets.F15_RETRACTION, "actuator": presets.PAPER_ACTUATOR_TEST}[name]
    with pytest.warns(DeprecationWarning):
        assert baselines.observation_scales(config) == env_module.observation_scales(config)
