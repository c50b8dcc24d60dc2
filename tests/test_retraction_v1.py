"""The in-service retraction physics (MODEL.md sections 9 and 10): v0 unchanged, then each new piece with numbers.

* v0 unchanged: every figure of ``tests/data/v0_retraction_reference.json`` (recorded on the v0 code by
  ``tests/data/make_v0_retraction_reference.py``: the retraction in each mode, the actuator test, env episodes
  under the classical controllers) at 1e-12 relative; and within one run, a fitted but open latch leaves the
  trajectory bit for bit v0's up to the capture.
* The hydraulic natural frequency at mid-stroke and near each end against ``√(K_B·c_y²·(1/V_1 + 1/V_2)/M_eff)``:
  from the linearization of the derivative kernel (central differences) and from a small-perturbation run.
* The latch holds the leg at ``θ_up`` with the actuator unpressurized under the in-service gravity load.
* Energy balance within 0.5 % through the hook's capture, the stroke-dependent column and the piston's weight.
"""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from tolerances import cpu_kind, recorded_physics_rtol, v0_digests

from gear_env import presets, simulate, units
from gear_env.params import RetractionGeometry, RetractionLoads
from gear_env.params.retraction import LOCK_LIMIT_LOAD_FACTOR, matching_dead_volume
from gear_env.physics import integrate
from gear_env.physics import retraction as rt

DATA = Path(__file__).with_name("data")
REFERENCE = json.loads((DATA / "v0_retraction_reference.json").read_text())
#: Figures recorded on another run: 1e-12 on the CPU that recorded them, the measured cross-CPU spread on another
#: (tolerances.py).
RTOL = recorded_physics_rtol()
#: Energy residuals are differences of kJ-sized terms: compared to 1e-12 of that scale (J).
ENERGY_ATOL = 1e-9

V0 = presets.F15_RETRACTION
IN_SERVICE = presets.F15_RETRACTION_IN_SERVICE


def _reference_module():
    import sys

    sys.path.insert(0, str(DATA))
    try:
        import make_v0_retraction_reference as module
    finally:
        sys.path.pop(0)
    return module


def _close(got, expected, name, key):
    if isinstance(expected, str):  # "nan"
        assert math.isnan(got), (name, key)
    elif isinstance(expected, bool):
        assert got == expected, (name, key)
    else:
        atol = ENERGY_ATOL if "energy" in key else 0.0
        np.testing.assert_allclose(got, expected, rtol=RTOL, atol=atol, err_msg=f"{name}: {key}")


# v0 unchanged ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(REFERENCE["cases"]))
def test_v0_trajectories_are_the_recorded_ones(name):
    module = _reference_module()
    make, samples = {**module.retraction_cases(), **module.actuator_cases()}[name]
    recorded = REFERENCE["cases"][name]
    run = make()
    for key, value in recorded["metrics"].items():
        _close(run.metrics[key], value, name, key)
    index = recorded["samples"]
    np.testing.assert_array_equal(run.time[index], recorded["time"])
    for key, values in recorded["series"].items():
        _close(np.asarray(run.series[key])[index], values, name, key)


@pytest.mark.parametrize("name", list(REFERENCE["episodes"]))
def test_v0_episodes_are_the_recorded_ones(name):
    module = _reference_module()
    make_env, env_name, controller, seed = module.episode_cases()[name]
    observations, rewards, actions, infos, metrics = module.run_episode(make_env, env_name, controller, seed)
    recorded = REFERENCE["episodes"][name]
    assert len(rewards) == recorded["steps"]
    _close(float(np.sum(rewards)), recorded["return"], name, "return")
    for key, value in recorded["metrics"].items():
        _close(metrics[key], value, name, key)
    index, steps = recorded["samples"], recorded["reward_samples"]
    _close(observations[index], recorded["observations"], name, "observations")
    _close(rewards[steps], recorded["rewards"], name, "rewards")
    _close(actions[steps], recorded["actions"], name, "actions")
    for key, values in recorded["info"].items():
        _close(infos[key][index], values, name, key)


#: Digests of the whole trajectories and episodes on this CPU (tolerances.v0_digests), or None.
DIGESTS = v0_digests("retraction", REFERENCE["cases"])
EPISODE_DIGESTS = v0_digests("episodes", REFERENCE["episodes"])


@pytest.mark.skipif(DIGESTS is None, reason=f"no digests recorded for {cpu_kind()} (tests/data/record_cpu_digests.py)")
@pytest.mark.parametrize("name", list(REFERENCE["cases"]))
def test_v0_trajectories_are_bit_for_bit_on_a_cpu_with_digests(name):
    assert _reference_module().case_digest(name, REFERENCE["cases"][name]) == DIGESTS[name], "not bit-identical"


@pytest.mark.skipif(
    EPISODE_DIGESTS is None, reason=f"no digests recorded for {cpu_kind()} (tests/data/record_cpu_digests.py)"
)
@pytest.mark.parametrize("name", list(REFERENCE["episodes"]))
def test_v0_episodes_are_bit_for_bit_on_a_cpu_with_digests(name):
    digest = _reference_module().episode_digest(name, REFERENCE["episodes"][name])
    assert digest == EPISODE_DIGESTS[name], "not bit-identical to v0"


def test_an_open_latch_is_v0_up_to_the_capture():
    """The latch fitted, nothing else: bit for bit v0's trajectory until the hook closes, then held."""
    latched = replace(V0, geometry=replace(V0.geometry, latch=True))
    base, run = simulate.retraction(V0), simulate.retraction(latched)
    capture = int(np.argmax(run.series["latched"]))
    assert 600 < capture < 700
    for key in ("angle", "angle_rate", "load_pressure", "absorbed_energy", "actuator_force"):
        np.testing.assert_array_equal(run.series[key][:capture], base.series[key][:capture], err_msg=key)
    assert run.series["latched"][capture:].all()
    assert run.metrics["lock_torque_limit"] == rt.lock_torque_limit(V0)


def test_defaults_are_v0():
    geometry, loads = RetractionGeometry(), RetractionLoads()
    assert not geometry.latch and geometry.chamber_dead_volume is None and not loads.piston_weight
    params = rt.pack_retraction(V0)
    assert params[rt.LATCH] == params[rt.STROKE_VOLUMES] == params[rt.PISTON_WEIGHT] == 0.0
    assert rt.effective_volume(0.1, params) == V0.actuator.chamber_volume
    assert rt.weight_torque(0.4, params) == 0.0


# The chambers follow the stroke ---------------------------------------------------------------------------


def _undamped(config):
    """No gravity, air, friction, valve slope, leakage or seal damping: the leg on the oil column alone."""
    loads = replace(config.loads, load_factor=0.0, airspeed=0.0, hinge_viscous=0.0, hinge_coulomb=0.0)
    actuator = replace(config.actuator, flow_pressure_coefficient=0.0, leakage_coefficient=0.0, damping=0.0)
    return replace(config, loads=loads, actuator=actuator)


def _at_stroke(config, fraction):
    params = rt.pack_retraction(config)
    theta = float(rt._angle_at_length(params[rt.REST_LENGTH] - fraction * params[rt.FULL_STROKE], params, 1.7))
    return params, theta


def _closed_form(config, params, theta):
    """``√(K_B·c_y²·(1/V_1 + 1/V_2)/M_eff)`` (rad/s), ``M_eff = I/ℓ'² + M_a`` the leg's inertia at the piston."""
    length, rate, _ = rt.linkage(theta, params)
    v1, v2 = rt.chamber_volumes(params[rt.REST_LENGTH] - length, params)
    a = config.actuator
    mass = params[rt.LEG_INERTIA] / rate**2 + a.mass
    return math.sqrt(a.bulk_modulus * a.piston_area**2 * (1.0 / v1 + 1.0 / v2) / mass)


def _linearized_frequency(params, state, command):
    """``|λ|`` of the oscillating pair of the kernel's Jacobian in ``(θ, θ̇, P_L)`` (central differences)."""
    jacobian = np.zeros((3, 3))
    plus, minus = np.empty(len(state)), np.empty(len(state))
    for j, step in enumerate((1e-7, 1e-7, 1.0)):
        up, down = state.copy(), state.copy()
        up[j] += step
        down[j] -= step
        rt.retraction_derivatives(up, params, np.array([command]), plus)
        rt.retraction_derivatives(down, params, np.array([command]), minus)
        jacobian[:, j] = (plus[:3] - minus[:3]) / (2.0 * step)
    eigenvalues = np.linalg.eigvals(jacobian)
    return float(np.abs(eigenvalues[np.argmax(np.abs(eigenvalues.imag))]))


#: (fraction of the stroke, V_1, V_2 in m³, closed-form ω_n in rad/s) of the in-service chambers, measured.
FREQUENCIES = [(0.03, 4.688e-4, 8.512e-4, 46.04), (0.5, 6.6e-4, 6.6e-4, 50.81), (0.97, 8.512e-4, 4.688e-4, 25.01)]


@pytest.mark.parametrize(("fraction", "v1", "v2", "omega"), FREQUENCIES)
def test_hydraulic_natural_frequency_against_the_closed_form(fraction, v1, v2, omega):
    config = _undamped(IN_SERVICE)
    params, theta = _at_stroke(config, fraction)
    length, _, _ = rt.linkage(theta, params)
    np.testing.assert_allclose(rt.chamber_volumes(params[rt.REST_LENGTH] - length, params), (v1, v2), rtol=1e-3)
    closed = _closed_form(config, params, theta)
    assert closed == pytest.approx(omega, abs=0.01)
    state = np.zeros(len(rt.RETRACTION_STATE))
    state[rt.THETA] = theta  # at rest, unloaded: an equilibrium with the valve shut
    assert _linearized_frequency(params, state, 0.0) == pytest.approx(closed, rel=1e-9)
    # A small-perturbation run of the integrator: 0.1 MPa in the column, the period from the pressure's crossings.
    state[rt.PRESSURE] = 1.0e5
    dt = 2.0e-4
    states = integrate.trajectory(integrate.RETRACTION, state[None, :].copy(), params[None, :], np.zeros((1, 1)),
                                  dt, dt, 3000)[:, 0]  # fmt: skip
    pressure = states[:, rt.PRESSURE]
    crossings = np.flatnonzero((pressure[:-1] > 0.0) & (pressure[1:] <= 0.0))
    exact = crossings + pressure[crossings] / (pressure[crossings] - pressure[crossings + 1])
    period = (exact[-1] - exact[0]) / (len(exact) - 1) * dt
    assert 2.0 * math.pi / period == pytest.approx(closed, rel=2e-3)


def test_the_column_stiffens_toward_each_end_and_matches_v0_at_mid_stroke():
    config = _undamped(IN_SERVICE)
    params, theta = _at_stroke(config, 0.5)
    mid = rt.effective_volume(0.5 * params[rt.FULL_STROKE], params)
    assert mid == pytest.approx(V0.actuator.chamber_volume, rel=1e-12)  # matching_dead_volume keeps v0's oil
    ends = [rt.effective_volume(f * params[rt.FULL_STROKE], params) for f in (0.0, 1.0)]
    np.testing.assert_allclose(ends, mid / 1.105, rtol=2e-3)  # 10.5 % stiffer at either end
    # With the in-service loads (gravity, the loaded actuator, damping) the mode sits above the column's alone:
    # the load's own stiffness (F·ℓ'', gravity) adds 3 % mid-stroke and 13 % at the up-lock end.
    for fraction, low, high in ((0.5, 1.02, 1.04), (0.97, 1.11, 1.15)):
        params, theta = _at_stroke(IN_SERVICE, fraction)
        gravity, drag, _, _, _ = rt.retraction_loads(theta, 0.0, params)
        _, rate, _ = rt.linkage(theta, params)
        a = IN_SERVICE.actuator
        pressure = (gravity + drag + rt.weight_torque(theta, params)) / rate / a.piston_area
        state = np.zeros(len(rt.RETRACTION_STATE))
        state[rt.THETA], state[rt.PRESSURE] = theta, pressure
        command = (a.flow_pressure_coefficient + a.leakage_coefficient) * pressure / a.flow_gain
        ratio = _linearized_frequency(params, state, command) / _closed_form(IN_SERVICE, params, theta)
        assert low < ratio < high, (fraction, ratio)


def test_energy_of_the_column_follows_the_stroke():
    """Valve shut, no losses, volumes following the stroke: the balance closes with the oil's carried energy."""
    config = _undamped(IN_SERVICE)
    config = replace(config, loads=replace(config.loads, load_factor=1.0))
    params, theta = _at_stroke(config, 0.9)
    state = np.zeros((1, len(rt.RETRACTION_STATE)))
    state[0, rt.THETA], state[0, rt.OMEGA] = theta, 0.3
    states = integrate.trajectory(integrate.RETRACTION, state, params[None, :], np.zeros((1, 1)), 2e-3, 2e-4, 500)
    oil = 0.5 * rt.effective_volume(params[rt.REST_LENGTH] - rt.linkage(states[:, 0, rt.THETA], params)[0], params)
    oil = oil / config.actuator.bulk_modulus * states[:, 0, rt.PRESSURE] ** 2
    assert oil.max() > 1.0
    residual = rt.retraction_energy_residual(states[:, 0], params)
    assert np.abs(residual).max() < 1e-6 * oil.max()


# The latch ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("theta", [0.0, 0.8, 1.6])
def test_piston_weight_torque_by_hand(theta):
    """The rod end ``B`` slides toward the cylinder's end ``A`` by ``dy = −ℓ'·dθ``: gravity does ``M_a·g_b·û·dy``
    on the piston, ``û = (A − B)/ℓ``, ``g_b = g·n·(−sin γ, −cos γ)`` in body axes.  Retracting lifts the piston
    (A is above the leg), so the torque resists the swing.  By hand with a central difference for ``ℓ'``."""
    g, loads = IN_SERVICE.geometry, IN_SERVICE.loads
    params = rt.pack_retraction(IN_SERVICE)

    a, n = g.leg_attach_distance, g.leg_attach_offset

    def rod_end(angle):
        s, c = math.sin(angle), math.cos(angle)
        return np.array([a * s + n * c, -a * c + n * s])

    attach = np.array([g.airframe_attach_x, g.airframe_attach_z])
    h = 1e-6
    rate = (np.linalg.norm(rod_end(theta + h) - attach) - np.linalg.norm(rod_end(theta - h) - attach)) / (2 * h)
    along = (attach - rod_end(theta)) / np.linalg.norm(attach - rod_end(theta))
    pitch = loads.pitch_attitude
    gravity = units.STANDARD_GRAVITY * loads.load_factor * np.array([-math.sin(pitch), -math.cos(pitch)])
    expected = IN_SERVICE.actuator.mass * float(gravity @ along) * -rate
    assert float(rt.weight_torque(np.array(theta), params)) == pytest.approx(expected, rel=1e-8)
    assert expected < 0.0
    # Off (v0), no torque.
    assert float(rt.weight_torque(np.array(theta), rt.pack_retraction(V0))) == 0.0


def test_lock_torque_limit_is_the_stowed_leg_at_the_limit_load_factor():
    first_moment = rt.leg_mass_properties(IN_SERVICE.geometry).first_moment
    limit = rt.lock_torque_limit(IN_SERVICE)
    assert limit == pytest.approx(first_moment * units.STANDARD_GRAVITY * LOCK_LIMIT_LOAD_FACTOR, rel=1e-15)
    assert limit == pytest.approx(5937.5, abs=0.1)
    given = replace(IN_SERVICE, geometry=replace(IN_SERVICE.geometry, lock_torque_limit=4000.0))
    assert rt.lock_torque_limit(given) == 4000.0


@pytest.mark.parametrize(
    ("pitch", "load_factor"), [(math.radians(12.0), 1.0), (math.radians(20.0), 1.5), (math.radians(0.0), 0.8)]
)
def test_the_latch_holds_the_leg_unpressurized(pitch, load_factor):
    """Latched at θ_up, the actuator's force zero (unpressurized), the in-service loads: the leg stays at θ_up
    deflected by the hook's spring alone, ``(τ_gravity + τ_drag + τ_weight)/k_lock`` (0.15 mrad at 1 g), within
    1 % of that; the v0 stop lets it fall back to the down-lock."""
    loads = replace(IN_SERVICE.loads, pitch_attitude=pitch, load_factor=load_factor)
    config = replace(IN_SERVICE, loads=loads)
    params = rt.pack_retraction(config, force_input=True)
    up = config.geometry.up_lock_angle
    gravity, drag, _, _, _ = rt.retraction_loads(up, 0.0, params)
    static = (gravity + drag + rt.weight_torque(up, params)) / config.geometry.lock_stiffness
    assert -3e-4 < static < -1e-4  # gravity pulls the stowed leg back down, the hook holds it
    state = np.zeros((1, len(rt.RETRACTION_STATE)))
    state[0, rt.THETA], state[0, rt.LOCK_TIME] = up, 1e-3  # the hook closed
    states = integrate.trajectory(integrate.RETRACTION, state, params[None, :], np.zeros((1, 1)), 0.01, 1e-3, 200)
    deflection = states[-1, 0, rt.THETA] - up
    assert deflection == pytest.approx(static, rel=1e-2)
    assert np.abs(states[:, 0, rt.THETA] - up).max() < 2.0 * abs(static)  # no more than the step's overshoot
    assert abs(states[-1, 0, rt.OMEGA]) < 1e-6
    assert np.all(rt.latched(states[:, 0], params))
    open_hook = rt.pack_retraction(replace(config, geometry=replace(config.geometry, latch=False)), force_input=True)
    fallen = integrate.trajectory(integrate.RETRACTION, state, open_hook[None, :], np.zeros((1, 1)), 0.01, 1e-3, 200)
    assert fallen[-1, 0, rt.THETA] < up - 0.5  # without the latch it falls


def test_full_input_slams_the_hook_and_the_peak_hold_is_accurate():
    """Full input arrives at 0.52 rad/s; the peak-hold state gives the impact's peak within 1 % of a 100 times finer
    run's sampled peak (10.26 against 10.35 kN·m)."""
    run = simulate.retraction(IN_SERVICE)
    capture = int(np.argmax(run.series["latched"]))
    assert run.series["angle_rate"][capture - 1] == pytest.approx(0.52, abs=0.01)
    peak = run.metrics["peak_lock_torque"]
    assert run.metrics["lock_overload"] and peak == pytest.approx(10.26e3, rel=1e-3)
    assert peak > 1.7 * run.metrics["lock_torque_limit"]
    fine = replace(IN_SERVICE, time_step=1e-4, max_substep=1e-5, duration=7.0)
    sampled = np.abs(simulate.retraction(fine).series["lock_torque"]).max()
    assert sampled == pytest.approx(10.35e3, rel=1e-3)
    assert peak == pytest.approx(sampled, rel=1e-2)
    # Held afterwards at the relief pressure: the hook takes the actuator's pull beyond the leg's weight.
    assert run.series["latched"][-1] and run.series["lock_torque"][-1] == pytest.approx(-1284.0, abs=5.0)


# Energy balance -------------------------------------------------------------------------------------------


def _reversing(t):
    return 1.0 if t < 3.0 else float(np.clip(-1.2 * np.cos(0.9 * (t - 3.0)) + 0.1, -1.0, 1.0))


@pytest.mark.parametrize(
    ("mode", "command", "worst"),
    [
        ("actuator", None, 1.1e-4),  # full input: the slam, then held at the relief pressure
        ("actuator", lambda t: 0.8 + 0.5 * math.sin(2.0 * t), 1.2e-5),
        ("actuator", _reversing, 1.6e-7),  # both ends of the chambers, the down-lock stop
        ("force", None, 5.2e-6),  # the constant-velocity force: a slow arrival
        ("force", "slam", 1.05e-3),  # 1.3 times that force: a 50 kN·m slam
    ],
)
def test_energy_balance_within_half_a_percent(mode, command, worst):
    if command == "slam":
        grid = np.linspace(0.0, IN_SERVICE.nominal_time, 4001)
        cruise = rt.constant_velocity_retraction(IN_SERVICE, grid)["actuator_force"]

        def command(t):
            return 1.3 * float(np.interp(t, grid, cruise))

    run = simulate.retraction(IN_SERVICE, mode, command)
    relative = run.metrics["max_energy_residual"] / abs(run.metrics["retraction_work"])
    assert relative < worst < 5e-3


# Validation -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: RetractionGeometry(lock_stiffness=0.0), "RetractionGeometry.lock_stiffness"),
        (lambda: RetractionGeometry(lock_stiffness=math.nan), "RetractionGeometry.lock_stiffness"),
        (lambda: RetractionGeometry(lock_damping=-1.0), "RetractionGeometry.lock_damping"),
        (lambda: RetractionGeometry(lock_torque_limit=-5.0), "RetractionGeometry.lock_torque_limit"),
        (lambda: RetractionGeometry(chamber_dead_volume=0.0), "RetractionGeometry.chamber_dead_volume"),
        (lambda: RetractionGeometry(chamber_dead_volume=math.inf), "RetractionGeometry.chamber_dead_volume"),
        (lambda: RetractionGeometry(latch=1), "RetractionGeometry.latch"),
        (lambda: RetractionLoads(piston_weight="yes"), "RetractionLoads.piston_weight"),
        (
            lambda: matching_dead_volume(RetractionGeometry(), replace(V0.actuator, chamber_volume=1e-5)),
            "chamber_volume",
        ),
    ],
)
def test_validation_names_the_field(make, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        make()


def test_preset_switches_everything_on():
    g = IN_SERVICE.geometry
    assert g.latch and IN_SERVICE.loads.piston_weight
    assert g.chamber_dead_volume == pytest.approx(4.566e-4, rel=1e-3)
    assert (g.lock_stiffness, g.lock_damping) == (5.0e6, 4.0e3)
    assert replace(IN_SERVICE, geometry=V0.geometry, loads=V0.loads) == V0


# The classical improvement for the ending (baselines.retraction.RetractionCushionLQR) ----------------------


def _in_service_episode(name):
    pytest.importorskip("control")
    from baselines.controller import make_controller, rollout
    from gear_env.envs.retraction import RetractionInServiceVectorEnv, observation_scales

    env = RetractionInServiceVectorEnv(1, IN_SERVICE, lock_observation=False)
    controller = make_controller("Retraction", name, V0, scales=observation_scales(IN_SERVICE))  # designed on v0
    metrics, _ = rollout(env, controller, seed=0)
    return metrics[0]


def test_cushion_design():
    pytest.importorskip("control")
    from baselines import retraction as rx

    design = rx.cushion_design(V0, IN_SERVICE, rx.DESIGN_TIME_FRACTION)
    assert design["gain"] == pytest.approx(1.81e4, rel=1e-2)  # N·m of hook per rad/s of arrival
    limit = rt.lock_torque_limit(IN_SERVICE)
    assert design["arrival_rate"] == pytest.approx(rx.ARRIVAL_MARGIN * limit / design["gain"])
    assert design["arrival_rate"] == pytest.approx(0.164, abs=1e-3)
    assert design["length"] == pytest.approx(0.0185, abs=2e-4)
    speed = design["speed"]
    assert np.all(np.diff(speed) <= 0.0) and speed[-1] == pytest.approx(design["arrival_speed"])
    before = design["stroke"] < design["stroke"][-1] - design["length"]
    assert np.all(design["force_change"][before] == 0.0) and np.all(design["force_change"][~before] < 0.0)
    # The cushion's schedule feeds the speed back with the stabilizing sign where the nominal one does not.
    controller = rx.RetractionCushionLQR(V0)
    assert controller.cushion_gains[-1, 0] > 0.0 > controller.gains[-1, 0]


def test_cushion_keeps_the_hook_below_its_limit_where_the_lqr_overloads_it():
    cushion, lqr = _in_service_episode("lqr_cushion"), _in_service_episode("lqr")
    limit = rt.lock_torque_limit(IN_SERVICE)
    assert lqr["lock_overload"] and lqr["peak_lock_torque"] > 1.7 * limit  # 10.3 kN·m
    assert not cushion["lock_overload"] and cushion["peak_lock_torque"] < 0.55 * limit  # 2.96 kN·m
    assert cushion["reached_uplock"] and cushion["retraction_time"] < IN_SERVICE.nominal_time  # 6.90 s
    assert cushion["force_rms_error"] < 400.0  # the path's force given up in the cushion (375 N; lqr 181 N)
