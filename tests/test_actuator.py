"""The servo-hydraulic actuator (MODEL.md section 5) against the paper's test and closed forms."""

from dataclasses import replace

import numpy as np
import pytest
from physics_checks import check_batch_equals_rows
from scipy.integrate import solve_ivp

from gear_env import presets, units
from gear_env.params.actuator import ActuatorParams, ActuatorTestConfig
from gear_env.params.retraction import retraction_actuator
from gear_env.physics import actuator as ac
from gear_env.physics import integrate
from gear_env.simulate.actuator import actuator_test, half_sine


@pytest.fixture(scope="module")
def simple():
    return actuator_test(presets.PAPER_ACTUATOR_TEST, model="simple")


@pytest.fixture(scope="module")
def compressible():
    return actuator_test(presets.PAPER_ACTUATOR_TEST, model="compressible")


def test_simple_model_ends_at_gain_times_four_and_holds(simple):
    actuator = presets.PAPER_ACTUATOR_TEST.actuator
    expected = actuator.flow_gain / actuator.piston_area * 4.0
    assert units.to_in(expected) == pytest.approx(4.0, rel=1e-12)  # the chosen c_x/c_y = 1 in/s
    assert simple.metrics["final_displacement"] == pytest.approx(expected, rel=1e-10)
    assert simple.metrics["final_length"] == pytest.approx(units.from_in(29.0), rel=1e-10)
    after = simple.time > 2.0 * np.pi + presets.PAPER_ACTUATOR_TEST.time_step
    held = simple["displacement"][after]
    assert np.ptp(held) < 1e-12  # holds: no leakage, no load
    # It ramps monotonically while the input is on.
    assert np.all(np.diff(simple["displacement"]) >= -1e-15)


def test_simple_model_follows_the_integral_of_the_input(simple):
    # y(t) = (c_x/c_y)·2·(1 − cos(t/2)) on the half sine, exactly at the sample times.
    t = simple.time
    on = t <= 2.0 * np.pi
    gain = presets.PAPER_ACTUATOR_TEST.actuator.velocity_gain
    np.testing.assert_allclose(simple["displacement"][on], gain * 2.0 * (1.0 - np.cos(0.5 * t[on])), atol=1e-12)


def test_compressible_model_overshoots_oscillates_and_leaks_back(compressible):
    m = compressible.metrics
    expected = m["expected_displacement"]
    assert m["peak_displacement"] > 1.05 * expected  # inertia overshoots the simple model
    y = compressible["displacement"]
    t = compressible.time
    # It oscillates: after the input ends the velocity changes sign several times.
    v = compressible["velocity"][t > 2.0 * np.pi]
    assert np.count_nonzero(np.diff(np.sign(v)) != 0) >= 4
    # ... about a centre that leaks back toward the start: the last period's mean is well below
    # the simple model's and below the first period's after the input.
    period = 2.0 * np.pi / presets.PAPER_ACTUATOR_TEST.actuator.natural_frequency
    first = y[(t > 2.0 * np.pi) & (t < 2.0 * np.pi + period)].mean()
    last = y[t > t[-1] - period].mean()
    assert last < 0.7 * expected
    assert last < first - 0.1 * expected
    assert last > 0.0  # toward 25 in, not past it
    assert m["final_displacement"] < expected


def test_compressible_model_matches_radau(compressible):
    """RK4 at the paper's step against a stiff solver on the same equations with the same held input."""
    config = presets.PAPER_ACTUATOR_TEST
    params = ac.pack_actuator(config.actuator)
    held = compressible["held_input"]

    def rhs(t, y, command):
        out = np.empty(3)
        ac.actuator_derivatives(y, params, command, out)
        return out

    time = compressible.time
    reference = np.empty((len(time), 3))
    state = np.zeros(3)
    reference[0] = state
    tolerances = {"method": "Radau", "rtol": 1e-10, "atol": [1e-12, 1e-12, 1e-6]}
    # One solve per held step while the input is on, so that the input's steps never fall inside a
    # solver step; one solve for the rest, where the input is zero.
    last_on = int(np.nonzero(held)[0].max())
    for k in range(last_on + 1):
        solution = solve_ivp(rhs, (time[k], time[k + 1]), state, args=(held[k : k + 1],), **tolerances)
        state = solution.y[:, -1]
        reference[k + 1] = state
    rest = solve_ivp(
        rhs, (time[last_on + 1], time[-1]), state, t_eval=time[last_on + 1 :], args=(np.zeros(1),), **tolerances
    )
    reference[last_on + 1 :] = rest.y.T
    error = np.abs(compressible["displacement"] - reference[:, 0]).max()
    assert error < 1e-7 * compressible.metrics["expected_displacement"]


def test_turbulent_model_runs_the_paper_test():
    trajectory = actuator_test(presets.PAPER_ACTUATOR_TEST, model="turbulent")
    m = trajectory.metrics
    assert m["peak_displacement"] > m["expected_displacement"]
    assert m["final_displacement"] < m["expected_displacement"]


@pytest.mark.parametrize("model", ["compressible", "turbulent"])
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_relief_valve_keeps_pressure_below_supply(model, direction):
    """Full input against a stiff load would build far more than P_s without the relief valve."""
    # The realistic retraction actuator: the paper-test one's soft oil would take minutes to build P_s.
    actuator = replace(
        retraction_actuator(), model=model, load_stiffness=1.0e6, leakage_coefficient=0.0, flow_pressure_coefficient=0.0
    )
    params = ac.pack_actuator(actuator)[None, :]
    state = np.zeros((1, 3))
    command = np.array([[direction]])
    pressures = []
    for _ in range(300):
        integrate.advance(integrate.ACTUATOR, state, params, command, 0.01, 0.01)
        pressures.append(state[0, ac.PRESSURE])
    pressures = np.array(pressures)
    supply = actuator.supply_pressure
    assert np.abs(pressures).max() <= supply
    assert direction * pressures[-1] > supply - actuator.relief_band  # it did reach the relief band
    # Without the relief valve the static pressure would be q/(leak) = unbounded; with the spring
    # K·y = c_y·P_L the piston stalls at the relief pressure.
    assert direction * state[0, ac.Y] == pytest.approx(actuator.piston_area * supply / 1.0e6, rel=0.03)


@pytest.mark.parametrize("load", [3.0e3, -3.0e3])
def test_a_closed_valve_holds_a_load_on_the_oil_and_load_springs(load):
    """Valve shut, no leakage: from rest the load compresses the oil to ``c_y·P_L = K·y + F_load`` and the
    piston settles at ``y = −F_load/(K + K_B·c_y²/V)`` (a load opposing positive ``y`` pushes it back)."""
    base = ActuatorParams(leakage_coefficient=0.0, flow_pressure_coefficient=0.0, load_force=load)
    oil = base.bulk_modulus * base.piston_area**2 / base.chamber_volume
    critical = 2.0 * np.sqrt((oil + base.load_stiffness) * base.mass)
    actuator = replace(base, damping=critical)  # a 1.2 s time constant: 30 s settle to far below 1e-6
    params = ac.pack_actuator(actuator)[None, :]
    state = np.zeros((1, 3))
    for _ in range(600):
        integrate.advance(integrate.ACTUATOR, state, params, np.zeros((1, 1)), 0.05, 0.01)
    settled = -load / (actuator.load_stiffness + oil)
    assert state[0, ac.Y] == pytest.approx(settled, rel=1e-6)
    assert actuator.piston_area * state[0, ac.PRESSURE] == pytest.approx(
        actuator.load_stiffness * settled + load, rel=1e-6
    )


def test_valve_laws_by_hand():
    actuator = ActuatorParams()
    params = ac.pack_actuator(actuator)
    x = np.array([0.5, -0.25, 1.0])
    p = np.array([1.0e6, -2.0e6, 0.0])
    np.testing.assert_allclose(
        ac.linear_valve_flow(x, p, actuator.flow_gain, actuator.flow_pressure_coefficient),
        actuator.flow_gain * x - actuator.flow_pressure_coefficient * p,
        rtol=1e-14,
    )
    turbulent = ac.turbulent_valve_flow(
        x,
        p,
        actuator.discharge_coefficient,
        actuator.port_area,
        actuator.supply_pressure,
        actuator.oil_density,
        actuator.transition_pressure,
    )
    by_hand = (
        actuator.discharge_coefficient
        * actuator.port_area
        * x
        * np.sqrt((actuator.supply_pressure - np.sign(x) * p) / actuator.oil_density)
    )
    np.testing.assert_allclose(turbulent, by_hand, rtol=1e-13)
    # The default port area makes the two laws agree at no load.
    turbulent_params = ac.pack_actuator(replace(actuator, model="turbulent"))
    assert ac.valve_flow(1.0, 0.0, turbulent_params) == pytest.approx(actuator.flow_gain, rel=1e-12)
    assert ac.valve_flow(1.0, 0.0, params) == pytest.approx(actuator.flow_gain, rel=1e-12)
    # Input clamped to the ports.
    assert ac.simple_velocity(ac.clamp_input(3.0), params) == pytest.approx(actuator.velocity_gain)


def test_relief_factor_scalar_and_array():
    supply, band = 10.0, 1.0
    assert ac.relief_factor(5.0, 1.0, supply, band) == 1.0
    assert ac.relief_factor(9.5, 1.0, supply, band) == pytest.approx(0.5)
    assert ac.relief_factor(10.0, 1.0, supply, band) == 0.0
    assert ac.relief_factor(10.0, -1.0, supply, band) == 1.0  # falling away from the limit is free
    np.testing.assert_allclose(
        ac.relief_factor(np.array([-9.5, -10.0, 0.0]), np.array([-1.0, -1.0, -1.0]), supply, band), [0.5, 0.0, 1.0]
    )


def test_derivatives_batch_equals_rows(rng):
    models = ["simple", "compressible", "turbulent"]
    # A load on every row: no preset has one, and its sign is the equation's, not a default's.
    params = np.stack([ac.pack_actuator(ActuatorParams(model=m, load_force=300.0)) for m in models])
    state = np.column_stack([rng.normal(0, 0.05, 3), rng.normal(0, 0.05, 3), rng.normal(0, 1e5, 3)])
    command = rng.uniform(-1, 1, (3, 1))
    batch, rates = check_batch_equals_rows(ac.actuator_derivatives, ac.actuator_stiffness_rate, state, params, command)
    # Compressible: the equations of MODEL.md section 5 by hand.
    a = ActuatorParams(load_force=300.0)
    y, v, p = state[1]
    x = command[1, 0]
    assert batch[1, 1] == pytest.approx(
        (a.piston_area * p - a.damping * v - a.load_stiffness * y - a.load_force) / a.mass, rel=1e-12
    )
    q = a.flow_gain * x - a.flow_pressure_coefficient * p
    assert batch[1, 2] == pytest.approx(
        a.bulk_modulus / a.chamber_volume * (q - a.leakage_coefficient * p - a.piston_area * v), rel=1e-12
    )
    assert batch[0, 0] == pytest.approx(a.velocity_gain * command[0, 0])
    assert batch[0, 1] == 0.0 and batch[0, 2] == 0.0
    # The stiffness bound covers the hydraulic natural frequency.
    assert rates[1] >= a.natural_frequency
    assert rates[0] == 0.0


def test_half_sine_input():
    np.testing.assert_allclose(half_sine([0.0, np.pi, 2.0 * np.pi, 7.0]), [0.0, 1.0, 0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bulk_modulus": -1.0}, "ActuatorParams.bulk_modulus"),
        ({"mass": 0.0}, "ActuatorParams.mass"),
        ({"transition_pressure": 3.0e7}, "ActuatorParams.transition_pressure"),
        ({"leakage_coefficient": -1e-12}, "ActuatorParams.leakage_coefficient"),
        ({"model": "magic"}, "ActuatorParams.model"),
        ({"relief_band": 3.0e7}, "ActuatorParams.relief_band"),
        ({"discharge_coefficient": 1.5}, "ActuatorParams.discharge_coefficient"),
        ({"load_force": float("nan")}, "ActuatorParams.load_force"),
    ],
)
def test_actuator_params_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ActuatorParams(**kwargs)


def test_actuator_test_config_validation():
    with pytest.raises(ValueError, match="ActuatorTestConfig.time_step"):
        ActuatorTestConfig(time_step=30.0)
    with pytest.raises(ValueError, match="ActuatorTestConfig.max_substep"):
        ActuatorTestConfig(max_substep=0.0)
    with pytest.raises(ValueError, match="ActuatorTestConfig.actuator"):
        ActuatorTestConfig(actuator="hydraulic")
