"""The nose-gear retraction (MODEL.md section 6): kinematics, mass properties, loads and dynamics."""

from dataclasses import replace

import numpy as np
import pytest
from physics_checks import check_batch_equals_rows
from scipy.integrate import solve_ivp

from gear_env import presets, units
from gear_env.params.actuator import ActuatorParams
from gear_env.params.retraction import RetractionConfig, RetractionGeometry, RetractionLoads, _length_and_rate
from gear_env.physics import integrate
from gear_env.physics import retraction as rt
from gear_env.simulate.retraction import retraction

CONFIG = presets.F15_RETRACTION
#: No drag, no hinge friction: only gravity, the actuator and the stops act.
STILL_AIR = replace(
    CONFIG.loads,
    airspeed=0.0,
    leg_drag_coefficient=0.0,
    wheel_drag_coefficient=0.0,
    hinge_viscous=0.0,
    hinge_coulomb=0.0,
)


def _geometry_args(params):
    return (
        params[..., rt.ATTACH_X],
        params[..., rt.ATTACH_Z],
        params[..., rt.LEG_ATTACH_DISTANCE],
        params[..., rt.LEG_ATTACH_OFFSET],
    )


@pytest.mark.parametrize("offset", [0.0, 0.06])
def test_length_rate_matches_central_differences(offset):
    config = replace(CONFIG, geometry=replace(CONFIG.geometry, leg_attach_offset=offset))
    params = rt.pack_retraction(config)
    args = _geometry_args(params)
    theta = np.linspace(0.0, config.geometry.up_lock_angle, 41)
    h = 1e-5
    length = rt.actuator_length(theta, *args)
    rate = rt.actuator_length_rate(theta, *args)
    second = rt.actuator_length_second(theta, *args)
    fd_rate = (rt.actuator_length(theta + h, *args) - rt.actuator_length(theta - h, *args)) / (2 * h)
    fd_second = (rt.actuator_length_rate(theta + h, *args) - rt.actuator_length_rate(theta - h, *args)) / (2 * h)
    np.testing.assert_allclose(rate, fd_rate, atol=1e-9)
    np.testing.assert_allclose(second, fd_second, atol=1e-8)
    assert np.all(rate < 0.0)  # retraction shortens the actuator all the way
    # ℓ by hand at the down-lock: B = (offset, −a), A = (1.0, 0.35).
    g = config.geometry
    assert length[0] == pytest.approx(
        np.hypot(offset - g.airframe_attach_x, -g.leg_attach_distance - g.airframe_attach_z)
    )
    # Scalar calls agree with the array ones.
    assert rt.actuator_length_rate(theta[7], *[float(a) for a in args]) == pytest.approx(rate[7], rel=1e-14)


def test_the_linkage_is_measured_from_the_trunnion():
    """Moving the trunnion moves the leg's end with it; moving the trunnion and the airframe end together
    changes nothing (the kernels, the validation's copy of ``ℓ`` and a whole retraction)."""
    g = CONFIG.geometry
    shift = (0.1, -0.05)
    moved = replace(CONFIG, geometry=replace(g, trunnion_x=shift[0], trunnion_z=shift[1]))
    # At the down-lock the leg's end is at T + (n, −a) in the airframe's axes.
    length = rt.linkage(np.array([0.0]), rt.pack_retraction(moved))[0][0]
    end_x, end_z = shift[0] + g.leg_attach_offset, shift[1] - g.leg_attach_distance
    expected = np.hypot(end_x - g.airframe_attach_x, end_z - g.airframe_attach_z)
    assert length == pytest.approx(expected, rel=1e-14)
    attach = {"airframe_attach_x": g.airframe_attach_x + shift[0], "airframe_attach_z": g.airframe_attach_z + shift[1]}
    both = replace(moved, geometry=replace(moved.geometry, **attach))
    theta = np.linspace(0.0, g.up_lock_angle, 9)
    np.testing.assert_allclose(
        rt.linkage(theta, rt.pack_retraction(both)), rt.linkage(theta, rt.pack_retraction(CONFIG)), rtol=1e-12
    )
    # The parameters' validation measures the linkage with its own copy of ℓ(θ) and ℓ'(θ): the same numbers.
    for config in (moved, both):
        mine = _length_and_rate(config.geometry, theta)
        np.testing.assert_allclose(mine, rt.linkage(theta, rt.pack_retraction(config))[:2], rtol=1e-12)
    shifted, nominal = retraction(both).metrics, retraction(CONFIG).metrics
    assert shifted["retraction_time"] == pytest.approx(nominal["retraction_time"], rel=1e-9)
    assert shifted["peak_actuator_force"] == pytest.approx(nominal["peak_actuator_force"], rel=1e-9)


def test_default_linkage_numbers():
    params = rt.pack_retraction(CONFIG)
    length, rate, _ = rt.linkage(np.array([0.0, CONFIG.geometry.up_lock_angle]), params)
    assert units.to_in(length[0] - length[1]) == pytest.approx(16.6, abs=0.1)  # 0.42 m of stroke
    assert rate[0] == pytest.approx(-0.2515, abs=1e-3)
    assert rate[1] == pytest.approx(-0.1016, abs=1e-3)


def test_rod_inertia_closed_forms():
    m, length, diameter = 12.0, 1.3, 0.08
    # Solid rod about one end: m·(r²/4 + L²/3).
    assert rt.rod_inertia(m, 0.0, length, diameter) == pytest.approx(m * ((diameter / 2) ** 2 / 4 + length**2 / 3))
    # Thin-walled limit of a tube far out: m·d².
    assert rt.rod_inertia(m, 10.0, 10.0 + 1e-6, 1e-6, 0.9e-6) == pytest.approx(m * (10.0 + 0.5e-6) ** 2, rel=1e-12)
    # A tube by numerical integration over thin slices (each slice's own term m·(r_o²+r_i²)/4).
    ro, ri, start, end = 0.0635, 0.0508, 0.2, 1.2
    edges = np.linspace(start, end, 20001)
    middles = 0.5 * (edges[1:] + edges[:-1])
    dm = m / (len(edges) - 1)
    by_slices = np.sum(dm * ((ro**2 + ri**2) / 4 + middles**2 + np.diff(edges) ** 2 / 12))
    assert rt.rod_inertia(m, start, end, 2 * ro, 2 * ri) == pytest.approx(by_slices, rel=1e-9)


def test_leg_mass_properties_from_the_parts():
    g = CONFIG.geometry
    tube = 7850.0 * np.pi / 4 * (g.strut_outer_diameter**2 - g.strut_inner_diameter**2) * g.strut_length
    piston = 7850.0 * np.pi / 4 * g.piston_diameter**2 * g.piston_length
    axle = 7850.0 * np.pi / 4 * g.axle_diameter**2 * g.axle_length
    r = g.axle_distance
    legs = rt.leg_mass_properties(g)
    assert legs.mass == pytest.approx(tube + piston + axle + g.wheel_mass)
    assert legs.first_moment == pytest.approx(
        tube * g.strut_length / 2 + piston * (g.strut_length + g.piston_length / 2) + (axle + g.wheel_mass) * r
    )
    wheel = g.wheel_mass * (g.wheel_radius**2 / 2 + r**2)
    axle_i = axle * ((g.axle_diameter / 2) ** 2 / 2 + r**2)
    tube_i = tube * ((g.strut_outer_diameter**2 + g.strut_inner_diameter**2) / 16 + g.strut_length**2 / 3)
    piston_i = rt.rod_inertia(piston, g.strut_length, r, g.piston_diameter)
    assert legs.inertia == pytest.approx(tube_i + piston_i + axle_i + wheel, rel=1e-12)
    assert 60.0 < legs.mass < 120.0  # an F-15-sized nose leg


@pytest.mark.parametrize("theta", [0.3, 0.9, 1.5])
def test_static_torque_balance(theta):
    """A piston force F = τ_gravity/ℓ' (i.e. |τ_gravity|/(−ℓ')) holds the leg still at θ."""
    config = replace(CONFIG, loads=STILL_AIR)
    params = rt.pack_retraction(config, force_input=True)
    _, rate, _ = rt.linkage(theta, params)
    gravity = rt.gravity_torque(theta, params[rt.FIRST_MOMENT], params[rt.GRAVITY], params[rt.PITCH_ATTITUDE])
    hold = gravity / rate
    assert hold > 0.0  # it pulls
    state = np.array([theta, 0.0, 0.0, 0.0, 0.0, 0.0])  # RETRACTION_STATE, unlatched
    out = np.empty(len(rt.RETRACTION_STATE))
    rt.retraction_derivatives(state, params, np.array([hold]), out)
    assert abs(out[rt.OMEGA]) < 1e-12
    rt.retraction_derivatives(state, params, np.array([1.01 * hold]), out)
    assert out[rt.OMEGA] > 0.0
    # The same force from the oil: P_L = F/c_y with the valve shut and no leakage.
    actuator = replace(config.actuator, flow_pressure_coefficient=0.0, leakage_coefficient=0.0)
    hydraulic = rt.pack_retraction(replace(config, actuator=actuator))
    state[rt.PRESSURE] = hold / actuator.piston_area
    rt.retraction_derivatives(state, hydraulic, np.array([0.0]), out)
    assert abs(out[rt.OMEGA]) < 1e-12 and abs(out[rt.PRESSURE]) < 1e-6
    # And it stays there under the integrator.
    trajectory = integrate.trajectory(
        integrate.RETRACTION, state[None, :].copy(), hydraulic[None, :], np.zeros((1, 1)), 0.01, 1e-3, 100
    )
    assert np.abs(trajectory[:, 0, rt.THETA] - theta).max() < 1e-9


def test_gravity_and_drag_by_hand():
    params = rt.pack_retraction(CONFIG)
    loads, legs = CONFIG.loads, rt.leg_mass_properties(CONFIG.geometry)
    gravity, drag, hinge, stop, spring = rt.retraction_loads(np.array([0.0, 0.5]), np.zeros(2), params)
    weight = legs.first_moment * 9.80665 * loads.load_factor
    np.testing.assert_allclose(gravity, -weight * np.sin(np.array([0.0, 0.5]) + loads.pitch_attitude), rtol=1e-13)
    # Down-locked, at rest: the wind V normal to the leg, ½ρV²·C_d·(A/span)·span²/2, and the wheel's ½ρV²·C_dA·R.
    q = 0.5 * loads.air_density * loads.airspeed**2
    span = CONFIG.geometry.axle_distance
    leg = q * loads.leg_drag_coefficient * loads.leg_frontal_area * span / 2
    wheel = q * loads.wheel_drag_coefficient * loads.wheel_frontal_area * span
    assert drag[0] == pytest.approx(-(leg + wheel), rel=1e-12)
    assert hinge[0] == 0.0 and stop[0] == 0.0
    # Hinge friction opposes motion, Coulomb saturating above the cut-off.
    assert rt.hinge_friction_torque(1.0, 20.0, 50.0, 0.02) == pytest.approx(-70.0)
    assert rt.hinge_friction_torque(-0.01, 20.0, 50.0, 0.02) == pytest.approx(0.2 + 25.0)
    # Stops push back only beyond the limits.
    up = CONFIG.geometry.up_lock_angle
    torques, springs = rt.stop_torques(np.array([-0.01, 0.5, up + 0.01]), np.zeros(3), up, 1e6, 1e4)
    np.testing.assert_allclose(torques, [1e4, 0.0, -1e4])
    np.testing.assert_allclose(springs, torques)


def test_derivatives_batch_equals_rows(rng):
    params = np.stack([rt.pack_retraction(CONFIG), rt.pack_retraction(CONFIG, force_input=True)])
    state = np.column_stack([rng.uniform(0, 1.6, 2), rng.normal(0, 0.3, 2), rng.normal(0, 5e6, 2), np.zeros(2)])
    state = np.hstack([state, np.zeros((2, len(rt.RETRACTION_STATE) - state.shape[1]))])  # the latch's columns
    command = np.array([[0.7], [5000.0]])
    batch, _ = check_batch_equals_rows(rt.retraction_derivatives, rt.retraction_stiffness_rate, state, params, command)
    assert batch[1, rt.PRESSURE] == 0.0  # force input freezes the hydraulics


def test_energy_balance_of_an_unforced_swing():
    """Released at 70° with no actuator force, no friction, no drag: it falls onto the down-lock and bounces."""
    config = replace(CONFIG, loads=STILL_AIR, geometry=replace(CONFIG.geometry, stop_damping=0.0))
    params = rt.pack_retraction(config, force_input=True)
    state = np.array([[np.radians(70.0), 0.0, 0.0, 0.0, 0.0, 0.0]])
    states = integrate.trajectory(integrate.RETRACTION, state, params[None, :], np.zeros((1, 1)), 0.005, 2e-4, 400)
    theta = states[:, 0, rt.THETA]
    assert theta.min() < 0.0  # it reached the stop
    assert np.all(states[:, 0, rt.ABSORBED] == 0.0)  # nothing dissipates
    drop = float(
        rt.gravity_energy(0.0, *params[[rt.FIRST_MOMENT, rt.GRAVITY, rt.PITCH_ATTITUDE]])
        - rt.gravity_energy(theta[0], *params[[rt.FIRST_MOMENT, rt.GRAVITY, rt.PITCH_ATTITUDE]])
    )
    assert drop < -100.0  # hundreds of joules released
    residual = rt.retraction_energy_residual(states[:, 0], params)
    before = np.arange(len(theta)) < np.argmax(theta < 0.0)
    assert np.abs(residual[before]).max() < 1e-9 * abs(drop)  # smooth swing: RK4 at round-off
    assert np.abs(residual).max() < 1e-4 * abs(drop)  # the stop's kink costs a little


def test_energy_balance_on_the_oil_column():
    """Valve shut (x = 0), no leakage: the leg rings on the oil spring; kinetic + gravity + oil energy is constant."""
    actuator = replace(CONFIG.actuator, flow_pressure_coefficient=0.0, leakage_coefficient=0.0, damping=0.0)
    config = replace(CONFIG, loads=STILL_AIR, actuator=actuator)
    params = rt.pack_retraction(config)
    state = np.array([[0.8, 0.0, 0.0, 0.0, 0.0, 0.0]])
    states = integrate.trajectory(integrate.RETRACTION, state, params[None, :], np.zeros((1, 1)), 0.002, 2e-4, 500)
    pressure = states[:, 0, rt.PRESSURE]
    oil = 0.5 * actuator.chamber_volume / actuator.bulk_modulus * pressure**2
    assert oil.max() > 1.0  # the column is loaded
    residual = rt.retraction_energy_residual(states[:, 0], params)
    assert np.abs(residual).max() < 1e-6 * oil.max()


def test_energy_balance_of_the_actuated_retraction():
    """Everything on (valve, leakage, relief, drag, friction, stops): the absorbed energy closes the balance."""
    trajectory = retraction(CONFIG)
    assert trajectory.metrics["max_energy_residual"] < 1e-5 * trajectory.metrics["retraction_work"]


@pytest.mark.parametrize("load", [{"load_stiffness": 2.0e4}, {"load_force": 1.0e3}])
def test_energy_balance_of_a_prescribed_force_ignores_the_actuators_load(load):
    """A prescribed piston force replaces the hydraulic force with its load spring and load force: neither
    stores energy then (booked, they gave a residual of 99 % and 23 % of the work)."""
    config = replace(CONFIG, actuator=replace(CONFIG.actuator, **load))
    forced = retraction(config, mode="force")
    assert forced.metrics["max_energy_residual"] < 1e-5 * forced.metrics["retraction_work"]


def test_the_integrator_refuses_rows_of_another_model():
    """The compiled loops do not check bounds: a 4-entry retraction state would be read and written past its end."""
    params = rt.pack_retraction(CONFIG)[None, :]
    with pytest.raises(ValueError, match="state rows of 6 and parameter rows of"):
        integrate.advance(integrate.RETRACTION, np.zeros((1, 4)), params, np.zeros((1, 1)), 0.01, 1e-3)
    with pytest.raises(ValueError, match="got 6 and 3"):
        integrate.trajectory(integrate.RETRACTION, np.zeros((1, 6)), params[:, :3], np.zeros((1, 1)), 0.01, 1e-3, 2)
    with pytest.raises(ValueError, match="model must be one of"):
        integrate.advance(99, np.zeros((1, 6)), params, np.zeros((1, 1)), 0.01, 1e-3)


def test_constant_velocity_retraction_reaches_the_uplock_in_the_nominal_time():
    reference = retraction(CONFIG, mode="constant_velocity")
    up = CONFIG.geometry.up_lock_angle
    assert reference.metrics["retraction_time"] == pytest.approx(CONFIG.nominal_time, abs=1e-9)
    assert reference["angle"][-1] == pytest.approx(up, abs=1e-12)
    assert reference.metrics["reached_uplock"]
    np.testing.assert_allclose(np.diff(reference["stroke"]), np.diff(reference["stroke"])[0], rtol=1e-9)
    # Independently: integrate θ̇ = −v/ℓ'(θ) with the kernel's ℓ' and land on θ_up at T.
    params = rt.pack_retraction(CONFIG)
    speed = reference["stroke_rate"][0]
    solution = solve_ivp(
        lambda t, y: [-speed / float(rt.linkage(y[0], params)[1])],
        (0.0, CONFIG.nominal_time),
        [0.0],
        rtol=1e-11,
        atol=1e-12,
    )
    assert solution.y[0, -1] == pytest.approx(up, abs=1e-8)


def test_reference_force_drives_the_leg_along_the_path():
    """Forward dynamics under F_ref(t) (inverse dynamics) retrace the constant-velocity path."""
    config = CONFIG
    params = rt.pack_retraction(config, force_input=True)
    dt = config.time_step
    n = int(round(config.nominal_time / dt))
    path = rt.constant_velocity_retraction(config, np.arange(n + 1) * dt)
    midpoints = rt.constant_velocity_retraction(config, (np.arange(n) + 0.5) * dt)["actuator_force"]
    state = np.zeros((1, len(rt.RETRACTION_STATE)))
    state[0, rt.OMEGA] = path["angle_rate"][0]  # the path starts already moving
    angles = [0.0]
    for k in range(n):
        integrate.advance(integrate.RETRACTION, state, params[None, :], np.array([[midpoints[k]]]), dt, 1e-3)
        angles.append(state[0, rt.THETA])
    assert np.abs(np.array(angles) - path["angle"]).max() < 2e-3
    assert angles[-1] == pytest.approx(config.geometry.up_lock_angle, abs=2e-3)
    # The simulate API's "force" mode starts from rest, and still arrives within a few time steps.
    forced = retraction(config, mode="force")
    assert forced.metrics["retraction_time"] == pytest.approx(config.nominal_time, abs=0.1)


def test_actuator_driven_retraction():
    trajectory = retraction(CONFIG)
    m = trajectory.metrics
    assert m["reached_uplock"]
    assert 6.0 <= m["retraction_time"] <= 10.0  # a hydraulic gear retracts in 6 to 10 s
    supply = CONFIG.actuator.supply_pressure
    assert np.abs(trajectory["load_pressure"]).max() <= supply  # relief valve
    assert trajectory["load_pressure"][-1] > supply - CONFIG.actuator.relief_band  # holding at the up-lock
    up = CONFIG.geometry.up_lock_angle
    assert trajectory["angle"].max() < up + 0.01  # the up-lock stop holds it
    assert trajectory["angle"].min() > -0.01
    # Its force follows the constant-velocity reference once the start-up ringing has decayed.
    reference = retraction(CONFIG, mode="constant_velocity")
    mid = (trajectory["stroke"] > 0.1) & (trajectory["stroke"] < 0.3) & (trajectory.time < m["retraction_time"])
    f_ref = np.interp(trajectory["stroke"][mid], reference["stroke"], reference["actuator_force"])
    np.testing.assert_allclose(trajectory["actuator_force"][mid], f_ref, rtol=0.03)


def test_rk4_retraction_matches_radau():
    """The actuator-driven retraction (x = 1, through the up-lock impact) against scipy's Radau."""
    config = replace(CONFIG, duration=7.0)
    params = rt.pack_retraction(config)
    start = rt.retraction_initial_state(config, params)
    dt = 0.01
    n = int(round(config.duration / dt))
    ours = integrate.trajectory(
        integrate.RETRACTION, start[None, :].copy(), params[None, :], np.ones((1, 1)), dt, config.max_substep, n
    )[:, 0]
    command = np.ones(1)

    def rhs(t, y):
        out = np.empty(len(rt.RETRACTION_STATE))
        rt.retraction_derivatives(y, params, command, out)
        return out

    times = np.arange(n + 1) * dt
    atol = [1e-10, 1e-9, 1e-2, 1e-6, 1e-9, 1e-3]  # the latch's two states stay 0 here
    radau = solve_ivp(rhs, (0.0, config.duration), start, method="Radau", rtol=1e-9, atol=atol, t_eval=times)
    assert radau.success
    theta_error = np.abs(ours[:, rt.THETA] - radau.y[rt.THETA])
    pressure_error = np.abs(ours[:, rt.PRESSURE] - radau.y[rt.PRESSURE]) / config.actuator.supply_pressure
    impact = times[np.argmax(ours[:, rt.THETA] > config.geometry.up_lock_angle)]
    assert 6.0 < impact < 6.6  # the comparison includes the up-lock
    before, after = times < impact - 0.05, times > impact + 0.2
    assert theta_error[before].max() < 1e-6
    assert pressure_error[before].max() < 1e-5
    # The stop's damping switches on with a jump at contact, where RK4 drops to first order.
    assert theta_error.max() < 5e-5
    assert pressure_error.max() < 1e-3
    assert theta_error[after].max() < 1e-8  # both settle on the same held state


def test_reference_path_and_user_table():
    stroke, force = rt.reference_path(CONFIG)
    assert stroke[0] == 0.0 and np.all(np.diff(stroke) > 0.0)
    assert rt.reference_force(CONFIG, stroke[10]) == pytest.approx(force[10])
    table = ((0.0, 0.2, 0.4), (1000.0, 3000.0, 2000.0))
    measured = replace(CONFIG, reference_table=table)
    np.testing.assert_allclose(rt.reference_force(measured, [0.1, 0.3]), [2000.0, 2500.0])


def test_initial_state_rests_on_the_downlock():
    params = rt.pack_retraction(CONFIG)
    state = rt.retraction_initial_state(CONFIG, params)
    out = np.empty(len(rt.RETRACTION_STATE))
    rt.retraction_derivatives(state, params, np.zeros(1), out)
    assert state[rt.THETA] < 0.0
    assert abs(out[rt.OMEGA]) < 1e-6


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: RetractionGeometry(up_lock_angle=3.5), "RetractionGeometry.up_lock_angle"),
        (lambda: RetractionGeometry(up_lock_angle=0.0), "RetractionGeometry.up_lock_angle"),
        # An up-lock a nanoradian from the down-lock: a stroke of 2.5e-10 m, below the 1 cm floor.
        (lambda: RetractionGeometry(up_lock_angle=1e-9), r"RetractionGeometry.up_lock_angle.*2\.5\d*e-10 m"),
        (lambda: RetractionGeometry(strut_length=-1.0), "RetractionGeometry.strut_length"),
        (lambda: RetractionGeometry(wheel_mass=0.0), "RetractionGeometry.wheel_mass"),
        (lambda: RetractionGeometry(strut_inner_diameter=0.2), "RetractionGeometry.strut_inner_diameter"),
        # Airframe point aft of the trunnion: dℓ/dθ changes sign at 41°, a singular linkage.
        (lambda: RetractionGeometry(airframe_attach_x=-0.3), "RetractionGeometry.airframe_attach_x"),
        # Up-lock past the linkage's dead centre at 109°.
        (lambda: RetractionGeometry(up_lock_angle=np.radians(115.0)), "dℓ/dθ"),
        (lambda: RetractionLoads(air_density=0.0), "RetractionLoads.air_density"),
        (lambda: RetractionLoads(pitch_attitude=2.0), "RetractionLoads.pitch_attitude"),
        (lambda: RetractionLoads(hinge_coulomb=-1.0), "RetractionLoads.hinge_coulomb"),
        (lambda: RetractionConfig(actuator=ActuatorParams(model="simple")), "RetractionConfig.actuator.model"),
        (lambda: RetractionConfig(nominal_time=0.0), "RetractionConfig.nominal_time"),
        (lambda: RetractionConfig(reference_table=((0.0, 0.0), (1.0, 2.0))), "RetractionConfig.reference_table"),
        (lambda: RetractionConfig(reference_table=((0.0, 1.0), (0.0, 0.0))), "reference_table needs a non-zero"),
        (lambda: RetractionConfig(geometry="F-15"), "RetractionConfig.geometry"),
    ],
)
def test_validation_names_the_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_a_retraction_of_another_config_is_refused_by_name():
    with pytest.raises(ValueError, match="config must be a RetractionConfig, got DropTestConfig"):
        retraction(presets.F15_DROP_TEST)


def test_unknown_mode():
    with pytest.raises(ValueError, match="mode"):
        retraction(CONFIG, mode="teleport")


def test_reference_path_on_the_cached_kinematics_is_the_constant_velocity_retraction():
    # The path's linkage kinematics are cached by geometry; the loads are the episode's own.
    windy = replace(CONFIG, loads=replace(CONFIG.loads, load_factor=1.7, airspeed=95.0, pitch_attitude=0.25))
    longer = replace(
        CONFIG, geometry=replace(CONFIG.geometry, leg_attach_distance=1.02 * CONFIG.geometry.leg_attach_distance)
    )
    nominal = rt.reference_path(CONFIG)
    for config in (windy, longer, CONFIG):
        stroke, force = rt.reference_path(config)
        path = rt.constant_velocity_retraction(config, np.linspace(0.0, config.nominal_time, 201))
        assert np.array_equal(stroke, path["stroke"]) and np.array_equal(force, path["actuator_force"])
        assert np.array_equal(force, rt.reference_path(config, params=rt.pack_retraction(config))[1])
    assert not np.array_equal(rt.reference_path(windy)[1], nominal[1])
    assert not np.array_equal(rt.reference_path(longer)[0], nominal[0])


def test_rest_angle_balances_the_stop_against_gravity_and_drag():
    params = rt.pack_retraction(CONFIG)
    theta = rt.rest_angle(params)
    gravity, drag, _, _, _ = rt.retraction_loads(theta, 0.0, params)
    assert theta < 0.0
    assert CONFIG.geometry.stop_stiffness * theta == pytest.approx(gravity + drag, rel=1e-9)
