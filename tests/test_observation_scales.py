"""Each env's ``observation_scales`` is the calibration its kernel uses, and the controllers' one, bit for bit."""

import importlib
from dataclasses import replace

import numpy as np
import pytest

from gear_env import presets, simulate, units
from gear_env.envs import actuator, drop_test, retraction
from gear_env.physics import retraction as rt

RETRACTIONS = [
    presets.F15_RETRACTION,
    replace(presets.F15_RETRACTION, nominal_time=5.0),
    replace(presets.F15_RETRACTION, loads=replace(presets.F15_RETRACTION.loads, load_factor=1.5)),
]
ACTUATOR_TESTS = [presets.PAPER_ACTUATOR_TEST, replace(presets.PAPER_ACTUATOR_TEST, duration=10.0)]


@pytest.mark.parametrize("config", RETRACTIONS)
def test_retraction_scales_are_the_linkage_and_the_working_model_path(config):
    # The full stroke from the linkage itself (MODEL.md: y = ℓ(0) − ℓ(θ)); the force as the paper's
    # constant-velocity experiment reports it (simulate.retraction: the same inverse dynamics as the reference
    # path, so this pins the definition, the peak |F| of that path, not the dynamics).
    params = rt.pack_retraction(config)
    up = config.geometry.up_lock_angle
    full_stroke = rt.linkage(0.0, params)[0] - rt.linkage(up, params)[0]
    working_model = simulate.retraction(config, mode="constant_velocity")
    assert retraction.observation_scales(config) == {
        "angle": up,
        "angle_rate": up / config.nominal_time,
        "stroke": pytest.approx(full_stroke, rel=1e-12),
        "force": pytest.approx(np.abs(working_model["actuator_force"]).max(), rel=1e-12),
        "pressure": config.actuator.supply_pressure,
        "time": config.nominal_time,
    }


@pytest.mark.parametrize("config", ACTUATOR_TESTS)
@pytest.mark.parametrize("amplitude", [None, 0.1])
def test_actuator_scales_are_the_half_sine_stroke(config, amplitude):
    a = config.actuator
    got = actuator.observation_scales(config, amplitude)
    # The simple model's stroke over the half sine x = sin(t/2), ∫ c_x/c_y·x dt: the paper's 4 in.
    stroke = units.from_in(4.0) if amplitude is None else amplitude
    assert got == {
        "amplitude": pytest.approx(stroke, rel=1e-12),
        "velocity": a.velocity_gain,
        "pressure": a.supply_pressure,
        "time": config.duration,
    }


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
    baselines = importlib.import_module(f"baselines.{name}")
    assert hasattr(baselines, "observation_scales"), "the deprecated alias is gone: delete this test with it"
    env_module = {"retraction": retraction, "actuator": actuator}[name]
    config = {"retraction": presets.F15_RETRACTION, "actuator": presets.PAPER_ACTUATOR_TEST}[name]
    with pytest.warns(DeprecationWarning):
        assert baselines.observation_scales(config) == env_module.observation_scales(config)
