"""The in-service drop-test physics (MODEL.md sections 8.1–8.5) against the figures of MODEL.md section 10.

v0 unchanged: against the figures recorded before section 8 (``tests/data/v0_drop_reference.json``), and in
one run, the in-service code with every section-8 field at its default (or switched off by its neutral value)
against the laboratory drop.
"""

import importlib.util
import json
import math
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
from physics_checks import check_batch_equals_rows
from scipy.integrate import solve_ivp
from tolerances import cpu_kind, recorded_physics_rtol, v0_digests

from gear_env import DropParams, StrutParams, TireParams, metrics, presets, simulate, units
from gear_env.params.drop import IN_SERVICE_FIELDS
from gear_env.physics import drop as dp
from gear_env.physics import integrate
from gear_env.physics import strut as st
from gear_env.simulate.drop import thermal_exponent

DATA = Path(__file__).with_name("data")
NOMINAL = presets.F15_DROP_TEST
IN_SERVICE = presets.F15_IN_SERVICE_DROP
#: Physics figures recorded on another run: 1e-12 on the CPU that recorded them, the measured cross-CPU spread on
#: another (tolerances.py).
PHYSICS_RTOL = recorded_physics_rtol()


def _reference_maker():
    spec = importlib.util.spec_from_file_location("make_v0_drop_reference", DATA / "make_v0_drop_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


REFERENCE = json.loads((DATA / "v0_drop_reference.json").read_text())
MAKER = _reference_maker()
#: Recorded metrics that were a defect of the metric, since fixed, and their recorded value: the free fall's first
#: compression was searched from t = 0, where the strut resting on its stop has a rate of ±1e-14 m/s by round-off
#: (so an efficiency of 0). The physics is unchanged: the series the figure is computed from are still compared, and
#: ``test_a_free_fall_has_the_figures_of_its_touchdown`` checks the corrected figure.
CORRECTED_METRICS = {"free_fall_18.65in": {"efficiency": 0.0}}


def _assert_same_figure(got, expected, name):
    if isinstance(expected, bool):
        assert got == expected, name
    elif isinstance(expected, str):  # NaN recorded as "nan"
        assert math.isnan(got) and expected == "nan", name
    else:
        assert got == pytest.approx(expected, rel=PHYSICS_RTOL, abs=1e-300), name


# v0 unchanged -------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", list(REFERENCE["cases"]))
def test_v0_figures_recorded_before_section_8_are_unchanged(case):
    """Every metric and sampled series of the v0 cases at 1e-12 (on another CPU, the cross-CPU spread), the same
    keys; the next test checks the whole series bit for bit."""
    recorded = REFERENCE["cases"][case]
    kind, make, samples = MAKER.cases()[case]
    run = make()
    kept = [name for name in run.metrics if name in recorded["metrics"]]
    assert kept == list(recorded["metrics"])
    # No in-service key for a v0 config; a drop's metrics have gained bound_ratio since the recording.
    assert {name for name in run.metrics if name not in recorded["metrics"]} <= {"bound_ratio"}
    assert list(run.series) == list(recorded["series"])
    corrected = CORRECTED_METRICS.get(case, {})
    for name, value in recorded["metrics"].items():
        if name in corrected:
            assert value == corrected[name], name  # the record is what this table says it is
        else:
            _assert_same_figure(run.metrics[name], value, name)
    assert list(samples) == recorded["samples"]
    for name, values in recorded["series"].items():
        got = np.asarray(run.series[name])[recorded["samples"]]
        scale = max(np.max(np.abs(values)), 1e-300)
        np.testing.assert_allclose(got, values, rtol=PHYSICS_RTOL, atol=PHYSICS_RTOL * scale, err_msg=name)


#: The whole series' digests on this CPU: the reference's own where it was recorded (tolerances.REFERENCE_CPU),
#: this CPU's recorded ones (tests/data/record_cpu_digests.py) elsewhere.
DIGESTS = v0_digests("drop", REFERENCE["cases"])


@pytest.mark.skipif(DIGESTS is None, reason=f"no digests recorded for {cpu_kind()} (tests/data/record_cpu_digests.py)")
@pytest.mark.parametrize("case", list(REFERENCE["cases"]))
def test_v0_series_are_bit_for_bit_on_a_cpu_with_digests(case):
    """The whole series of each v0 case, bit for bit, on a CPU whose digests are recorded."""
    recorded = REFERENCE["cases"][case]
    run = MAKER.cases()[case][1]()
    assert MAKER.digest(run, list(recorded["series"])) == DIGESTS[case], "not bit-identical to v0"


def _defaults(kind):
    return {f.name: f.default for f in fields(kind)}


def _with_section_8_defaults(config):
    groups = {"strut": StrutParams, "tire": TireParams, "drop": DropParams}
    return replace(
        config,
        **{
            group: replace(getattr(config, group), **{n: _defaults(groups[group])[n] for n in IN_SERVICE_FIELDS[group]})
            for group in groups
        },
    )


def _neutral(config):
    """Every section-8 field off its default but neutral: no forward speed, polytropic gas, no rebound, no limit."""
    strut = replace(
        config.strut,
        heat_capacity_ratio=1.3,  # unused by the polytropic gas
        service_temperature=300.0,
        fore_aft_frequency=40.0,
        fore_aft_damping_ratio=0.3,
        bearing_friction=0.2,
        axle_to_bearing=0.6,
        bearing_separation=0.3,
    )
    tire = replace(config.tire, rolling_radius=0.3, wheel_inertia=1.1, peak_friction=0.5, slip_scale=0.1)
    return replace(config, strut=strut, tire=tire, drop=replace(config.drop, ambient_temperature=300.0))


V0_SERIES = tuple(simulate.drop_test(NOMINAL, t_end=0.01).series)


@pytest.mark.parametrize("orifice", [None, "schedule"], ids=["passive", "semi-active"])
def test_v1_code_at_defaults_gives_v0_in_one_run(orifice):
    schedule = None if orifice is None else MAKER._schedule
    # The in-service preset with its section-8 fields at their defaults is the laboratory config itself ...
    at_defaults = _with_section_8_defaults(IN_SERVICE)
    assert at_defaults == NOMINAL and not at_defaults.in_service
    # ... and with them off their defaults but neutral, the in-service code runs and gives v0's series.
    assert _neutral(NOMINAL).in_service
    v0 = simulate.drop_test(NOMINAL, orifice=schedule)
    neutral = simulate.drop_test(_neutral(NOMINAL), orifice=schedule)
    for name in V0_SERIES:
        np.testing.assert_array_equal(neutral[name], v0[name], err_msg=name)
    # Neutral but not default: the in-service series are there, and flat.
    assert neutral.metrics["peak_drag_force"] == 0.0 and math.isnan(neutral.metrics["spin_up_time"])
    assert np.all(neutral["gas_temperature"] == 300.0) and np.all(neutral["wheel_speed"] == 0.0)


def test_v0_metric_keys_only_for_a_v0_config():
    # The recorded v0 keys and bound_ratio, a drop's figure added to drop_metrics since the recording.
    v0_keys = set(REFERENCE["cases"]["F15_DROP_TEST"]["metrics"]) | {"bound_ratio"}
    assert set(simulate.drop_test(NOMINAL, t_end=0.2).metrics) == v0_keys
    extra = set(simulate.drop_test(IN_SERVICE, t_end=0.2).metrics) - v0_keys
    assert extra == {
        "peak_drag_force",
        "peak_drag_force_W",
        "spin_up_time",
        "peak_fore_aft_deflection",
        "peak_gas_temperature",
        "effective_exponent",
    }
    with pytest.raises(ValueError, match="drag_force"):
        metrics.in_service_metrics(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), {}, IN_SERVICE)


def test_batch_mixing_v0_and_in_service_equals_single_runs():
    configs = [NOMINAL, IN_SERVICE, presets.IN_SERVICE_FAR25_LIMIT_DROP, presets.FAR25_RESERVE_DROP]
    for config, run in zip(configs, simulate.drop_tests(configs, t_end=0.5), strict=True):
        single = simulate.drop_test(config, t_end=0.5)
        assert run.series.keys() == single.series.keys()
        for name in run.series:
            np.testing.assert_array_equal(run[name], single[name], err_msg=name)


def test_kernels_on_a_batch_equal_each_row(rng):
    """The scalar branches the integrator takes and the array branches of a batch agree, v0 and in-service rows."""
    configs = [NOMINAL, IN_SERVICE, _neutral(presets.FAR25_LIMIT_DROP), presets.IN_SERVICE_FAR25_RESERVE_DROP] * 4
    params = np.stack([dp.pack_drop(c) for c in configs])
    state = np.stack([dp.drop_initial_state(c, c.strut.orifice_area) for c in configs])
    n = len(configs)
    state[:, dp.Z2] = rng.uniform(-0.01, 0.05, n)
    state[:, dp.Z1] = state[:, dp.Z2] + rng.uniform(-0.001, 0.37, n)
    state[:, [dp.V1, dp.V2]] = rng.uniform(-2.0, 4.0, (n, 2))
    state[:, dp.GAS_TEMPERATURE] = np.where(params[:, st.THERMAL_TIME_CONSTANT] > 0, rng.uniform(250, 350, n), 288.15)
    moving = params[:, dp.HORIZONTAL_SPEED] > 0
    state[:, dp.WHEEL_SPEED] = np.where(moving, rng.uniform(0.0, 230.0, n), 0.0)
    state[:, [dp.FORE_AFT, dp.FORE_AFT_RATE]] = np.where(moving[:, None], rng.uniform(-0.05, 0.05, (n, 2)), 0.0)
    command = rng.uniform(NOMINAL.strut.orifice_area_min, NOMINAL.strut.orifice_area_max, (n, 1))
    check_batch_equals_rows(dp.drop_derivatives, dp.drop_stiffness_rate, state, params, command)


# Section 10 ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(("tau", "exponent"), [(1e9, 1.4), (1e-6, 1.0)], ids=["adiabatic", "isothermal"])
def test_gas_stroked_at_constant_rate_keeps_its_polytrope(tau, exponent):
    """τ_th = 1e9 s: P·V^1.4 constant; 1e-6 s: P·V constant (within 0.1 %)."""
    strut = StrutParams(thermal_time_constant=tau)
    run = simulate.constant_velocity(strut, stroke_rate=units.from_in_per_s(50.0))
    volume = strut.gas_volume - strut.piston_area * run["stroke"]
    invariant = run["gas_pressure"] * volume**exponent
    assert np.max(np.abs(invariant / invariant[0] - 1.0)) < 1e-3
    # And not the other law: the test can tell them apart.
    other = run["gas_pressure"] * volume ** (2.4 - exponent)
    assert np.max(np.abs(other / other[0] - 1.0)) > 0.1


def test_static_stroke_isothermal_with_an_oil_deficit():
    """V_g·(1 − P_ext/P_static)/A_a = 10.92 in with ΔV = 5 % of V_ext (v0: 10.40 in), closed form and dynamic."""
    load = units.from_lbf(10_000.0)
    deficit = 0.05 * StrutParams().extended_volume
    isothermal = StrutParams(polytropic_exponent=1.0, oil_deficit=deficit)
    assert units.to_in(simulate.static_stroke(isothermal, load)) == pytest.approx(10.92, abs=0.005)
    assert units.to_in(simulate.static_stroke(StrutParams(polytropic_exponent=1.0), load)) == pytest.approx(
        10.40, abs=0.005
    )
    # The thermal gas settles at the isothermal stroke: the lumped mass at rest after its heat has gone to the wall.
    thermal = StrutParams(thermal_time_constant=presets.IN_SERVICE_THERMAL_TIME_CONSTANT, oil_deficit=deficit)
    assert simulate.static_stroke(thermal, load) == simulate.static_stroke(isothermal, load)
    run = simulate.lumped_mass(thermal, units.from_lb(10_000.0), units.from_ft_per_s(10.0), duration=6.0)
    assert units.to_in(run.metrics["final_stroke"]) == pytest.approx(10.92, abs=0.01)
    assert run["gas_temperature"][-1] == pytest.approx(StrutParams().service_temperature, abs=0.01)


def test_extended_pressure_at_minus_40_celsius():
    """P_ext·233.15/288.15 = 606.9 psi, packed and at the start of a drop.

    (750·233.15/288.15 = 606.845 psi: MODEL.md's 606.9 is that figure rounded twice.)
    """
    cold = replace(NOMINAL, drop=replace(NOMINAL.drop, ambient_temperature=233.15))
    packed = dp.pack_drop(cold)[st.EXTENDED_PRESSURE]
    assert packed == pytest.approx(NOMINAL.strut.extended_pressure * 233.15 / 288.15, rel=1e-15)
    assert units.to_psi(packed) == pytest.approx(606.9, abs=0.06)
    run = simulate.drop_test(cold, t_end=0.01)
    assert units.to_psi(run["gas_pressure"][0]) == pytest.approx(606.9, rel=1e-3)  # on the extension stop
    assert dp.pack_drop(NOMINAL)[st.EXTENDED_PRESSURE] == NOMINAL.strut.extended_pressure  # exactly, at 15 °C


def test_rebound_orifice_force():
    """−6,972 lbf at ṡ = −50 in/s through A_r = 0.1 in²; compression keeps the controlled area."""
    strut = StrutParams(rebound_orifice_area=units.from_in2(0.1))
    packed = st.pack_strut(strut)
    controlled = units.from_in2(0.4)
    rate = units.from_in_per_s(50.0)
    _, rebound, _, _ = st.strut_forces(0.1, -rate, controlled, packed, 288.15, 0.0)
    _, compression, _, _ = st.strut_forces(0.1, rate, controlled, packed, 288.15, 0.0)
    assert units.to_lbf(rebound) == pytest.approx(-6_972.0, rel=1e-3)
    assert units.to_lbf(compression) == pytest.approx(6_972.0 / 16.0, rel=1e-3)
    # Without a rebound orifice, v0: the controlled area both ways.
    _, v0, _, _ = st.strut_forces(0.1, -rate, controlled, st.pack_strut(StrutParams()), 288.15, 0.0)
    assert v0 == -compression


def test_spin_up_against_a_rigid_axle_under_constant_load():
    """t_su ≈ I_w·V_x/(μ_max·F_z·R²) within 5 %, the strut at rest under the weight (F_z = W), f_x = 500 Hz."""
    config = replace(
        NOMINAL,
        strut=replace(NOMINAL.strut, fore_aft_frequency=500.0),
        drop=replace(NOMINAL.drop, horizontal_speed=60.0, sink_rate=0.0),
    )
    weight = config.drop.weight
    state = dp.drop_initial_state(config, config.strut.orifice_area)
    deflection = weight / config.tire.stiffness
    stroke = simulate.static_stroke(config.strut, config.drop.sprung_mass * units.STANDARD_GRAVITY)
    state[[dp.Z1, dp.V1, dp.Z2, dp.V2]] = (deflection + stroke, 0.0, deflection, 0.0)
    params = dp.pack_drop(config)[None]
    command = np.array([[config.strut.orifice_area]])
    states = integrate.trajectory(integrate.DROP_TEST, state[None], params, command, 1e-4, 1e-4, 400)[:, 0]
    time = np.arange(len(states)) * 1e-4
    *_, tire, drag, ground_speed = dp.drop_loads(states, params[0], np.broadcast_to(command, (len(states), 1)))
    assert tire == pytest.approx(weight, rel=1e-6)  # constant vertical load
    measured = metrics.spin_up_time(time, states[:, dp.WHEEL_SPEED], ground_speed, states[:, dp.Z2], 0.27)
    tire_params = config.tire
    expected = tire_params.wheel_inertia * 60.0 / (tire_params.peak_friction * weight * tire_params.rolling_radius**2)
    assert measured == pytest.approx(expected, rel=0.05)
    assert measured > expected  # the tanh's linear end takes a little longer than saturated friction


def test_bearing_loads_for_a_given_drag(rng):
    """N_u = F_x·ℓ/b and N_l = F_x·(ℓ + b)/b exactly, with ℓ = ℓ_0 − s and b = b_0 + s."""
    strut = IN_SERVICE.strut
    packed = st.pack_strut(strut)
    stroke, drag = rng.uniform(-0.001, 0.36, 50), rng.uniform(-5e3, 5e4, 50)
    upper, lower = st.bearing_loads(stroke, drag, packed)
    arm, separation = strut.lower_bearing_distance - stroke, strut.bearing_separation + stroke
    np.testing.assert_array_equal(upper, drag * arm / separation)
    np.testing.assert_array_equal(lower, drag * (arm + separation) / separation)
    assert strut.lower_bearing_distance == strut.max_stroke + 0.15
    # Along a drop, and their friction in the strut force.
    run = simulate.drop_test(IN_SERVICE, t_end=0.3)
    arm = strut.lower_bearing_distance - run["stroke"]
    separation = strut.bearing_separation + run["stroke"]
    np.testing.assert_allclose(run["upper_bearing_load"], run["drag_force"] * arm / separation, rtol=1e-15)
    np.testing.assert_allclose(
        run["lower_bearing_load"], run["drag_force"] * (arm + separation) / separation, rtol=1e-15
    )
    normal = 0.08 * (np.abs(run["upper_bearing_load"]) + np.abs(run["lower_bearing_load"]))
    assert np.all(np.abs(run["bearing_friction_force"]) <= normal * (1 + 1e-12))
    assert np.max(run["bearing_friction_force"]) > 0.1 * run.metrics["peak_drag_force"]


def _drop_energy(run, config):
    """The energy a drop puts in up to each sample: touchdown kinetic energy and the net work of gravity and lift."""
    drop = config.drop
    work = (drop.sprung_mass * units.STANDARD_GRAVITY - drop.lift_ratio * drop.weight) * (
        run["sprung_position"] - run["sprung_position"][0]
    ) + drop.unsprung_mass * units.STANDARD_GRAVITY * (run["unsprung_position"] - run["unsprung_position"][0])
    return 0.5 * drop.total_mass * drop.sink_rate**2 + np.maximum(work, 0.0)


ENERGY_CASES = {
    "in-service seed drop": (IN_SERVICE, None),
    "in-service FAR 25 reserve": (presets.IN_SERVICE_FAR25_RESERVE_DROP, None),
    "cold day, 5 % oil deficit, rate-limited semi-active valve": (
        replace(
            IN_SERVICE,
            strut=replace(IN_SERVICE.strut, oil_deficit=0.05 * IN_SERVICE.strut.extended_volume),
            drop=replace(IN_SERVICE.drop, ambient_temperature=233.15, drop_height=0.05),
        ),
        "schedule",
    ),
    "hot day, smallest orifice, single friction": (
        replace(
            IN_SERVICE,
            strut=replace(IN_SERVICE.strut, friction_model="single"),
            drop=replace(IN_SERVICE.drop, ambient_temperature=323.15),
        ),
        NOMINAL.strut.orifice_area_min,
    ),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_in_service_energy_balance_at_every_step(case):
    """Vertical and spin kinetic, fore-aft spring and motion, gas (C·(T − T_a)), tire spring, absorbed (orifice,
    friction, stops, heat to the wall, slip, fore-aft damping), minus gravity/lift and the drag's work: within
    0.5 % of the drop's energy at every step (it closes to about 1e-6 of it)."""
    config, orifice = ENERGY_CASES[case]
    run = simulate.drop_test(config, orifice=MAKER._schedule if orifice == "schedule" else orifice)
    energy_in = _drop_energy(run, config)
    assert np.all(np.abs(run["energy_residual"]) <= 0.005 * energy_in)
    assert np.max(np.abs(run["energy_residual"])) <= 1e-4 * energy_in[-1]
    # The in-service terms are far above the tolerance: the balance would not close without any of them.
    spin = 0.5 * config.tire.wheel_inertia * run["wheel_speed"][-1] ** 2
    assert spin > 0.2 * energy_in[-1] and run["drag_work"][-1] > 1.5 * spin


def test_thermal_heat_is_dissipated_in_the_balance():
    """The heat to the wall is what the absorbed energy gains over the polytropic strut's (no spin-up)."""
    thermal = replace(NOMINAL, strut=IN_SERVICE.strut, tire=IN_SERVICE.tire)
    run = simulate.drop_test(thermal)
    assert thermal.in_service and np.max(np.abs(run["energy_residual"])) < 1e-6 * _drop_energy(run, thermal)[-1]
    capacity = thermal.strut.extended_pressure * thermal.strut.gas_volume / (0.4 * 288.15)
    internal = capacity * (run["gas_temperature"] - 288.15)
    assert np.max(internal) > 0.1 * _drop_energy(run, thermal)[-1]  # the gas's energy is carried by T
    assert run["gas_temperature"][-1] == pytest.approx(288.15, abs=2.0)  # back near the wall's temperature


def test_calibrated_thermal_time_constant_gives_the_papers_exponent():
    """1.10 ± 0.01 at the seed drop (the calibration's target to 1e-9; the full in-service drop too); a 5 ft/s drop
    lower, a 12 ft/s drop higher; re-calibrating finds the preset's value."""
    tau = presets.IN_SERVICE_THERMAL_TIME_CONSTANT
    assert thermal_exponent(NOMINAL, tau) == pytest.approx(1.1, abs=1e-9)
    assert simulate.drop_test(IN_SERVICE).metrics["effective_exponent"] == pytest.approx(1.10, abs=0.01)
    slow = thermal_exponent(replace(NOMINAL, drop=replace(NOMINAL.drop, sink_rate=units.from_ft_per_s(5.0))), tau)
    fast = thermal_exponent(replace(NOMINAL, drop=replace(NOMINAL.drop, sink_rate=units.from_ft_per_s(12.0))), tau)
    assert 1.0 < slow < 1.09 and 1.11 < fast < 1.4
    assert simulate.drop.calibrate_thermal_time_constant() == pytest.approx(tau, rel=1e-9)
    # The polytropic gas's effective exponent is its exponent.
    assert simulate.drop_test(_neutral(NOMINAL)).metrics["effective_exponent"] == pytest.approx(1.1, abs=1e-3)


def test_rk4_matches_radau_for_the_in_service_drop():
    """Peak ground force, peak drag and spin-up time within 0.5 % of a tight Radau solution of the same kernel."""
    t_end = 0.6
    run = simulate.drop_test(IN_SERVICE, t_end=t_end)
    params = dp.pack_drop(IN_SERVICE)
    command = np.array([IN_SERVICE.strut.orifice_area])

    def rhs(t, y):
        out = np.empty_like(y)
        dp.drop_derivatives(y, params, command, out)
        return out

    y0 = dp.drop_initial_state(IN_SERVICE, IN_SERVICE.strut.orifice_area)
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="Radau", rtol=1e-10, atol=1e-12, max_step=2e-4, t_eval=run.time)
    states = sol.y.T
    *_, tire, drag, ground_speed = dp.drop_loads(states, params, np.broadcast_to(command, (len(states), 1)))
    spin_up = metrics.spin_up_time(run.time, states[:, dp.WHEEL_SPEED], ground_speed, states[:, dp.Z2], 0.27)
    # The contract is 0.5 %; measured 1.4e-7 (peak), 2.4e-6 (drag), 1.2e-4 (spin-up): held to about 10 times those.
    assert run.metrics["peak_ground_force"] == pytest.approx(tire.max(), rel=1.5e-6)
    assert run.metrics["peak_drag_force"] == pytest.approx(np.abs(drag).max(), rel=3e-5)
    assert run.metrics["spin_up_time"] == pytest.approx(spin_up, rel=1e-3)


# Further checks of the in-service terms -----------------------------------------------------------


def test_valve_rate_limit_and_lag():
    """dA/dt = clip((A_cmd − A)/τ_v, −r, r): a bang-bang command moves the area at r at most, and reaches it."""
    strut = IN_SERVICE.strut
    config = replace(NOMINAL, strut=strut)
    low, high = strut.orifice_area_min, strut.orifice_area_max

    def bang_bang(t, state):
        return high if int(t / 0.03) % 2 else low

    run = simulate.drop_test(config, orifice=bang_bang, t_end=0.3)
    slope = np.abs(np.diff(run["orifice_area"])) / config.time_step
    assert np.max(slope) <= strut.valve_rate_limit * (1 + 1e-9)
    assert np.max(slope) > 0.99 * strut.valve_rate_limit
    # Without the limit the 2 ms lag alone moves it much faster.
    free = simulate.drop_test(
        replace(config, strut=replace(strut, valve_rate_limit=None)), orifice=bang_bang, t_end=0.3
    )
    assert np.max(np.abs(np.diff(free["orifice_area"]))) / config.time_step > 3 * strut.valve_rate_limit


def test_in_service_drop_figures():
    """The in-service seed drop: spin-up and spring-back loads of FAR 25.473's kind, the gas heating in compression."""
    m = simulate.drop_test(IN_SERVICE).metrics
    assert 0.5 < m["peak_drag_force_W"] < 0.8 * m["peak_ground_force_W"]
    assert 0.01 < m["spin_up_time"] < 0.05
    assert m["peak_fore_aft_deflection"] == pytest.approx(
        m["peak_drag_force"] / dp.pack_drop(IN_SERVICE)[dp.FORE_AFT_STIFFNESS], rel=0.3
    )
    assert 310.0 < m["peak_gas_temperature"] < 360.0
    run = simulate.drop_test(IN_SERVICE)
    assert np.min(run["drag_force"]) < -0.05 * m["peak_drag_force"]  # spring-back: the axle swings forward past 0
    assert run["wheel_speed"][-1] * 0.27 == pytest.approx(60.0 - run["fore_aft_rate"][-1], rel=1e-3)


def _rk4_amplification(z):
    return 1.0 + z + z**2 / 2.0 + z**3 / 6.0 + z**4 / 24.0


@pytest.mark.parametrize("config", [IN_SERVICE, presets.IN_SERVICE_FAR25_RESERVE_DROP], ids=["seed", "far25-reserve"])
def test_stiffness_rate_keeps_rk4_stable_along_an_in_service_drop(config):
    """At the longest sub-step the bound allows, ``h = 1/rate``, RK4 is stable on every decaying eigenvalue of the
    derivative kernel (central differences): the oscillatory ones inside ``|λ·h| < 1``, the real relaxations (the
    slip, about 4,000 1/s at the peak, and the bearings) inside ``1/RELAXATION_WEIGHT`` = 2 where RK4 still decays
    them monotonically."""
    params = dp.pack_drop(config)
    command = np.array([config.strut.orifice_area])
    start = dp.drop_initial_state(config, command[0])[None]
    states = integrate.trajectory(integrate.DROP_TEST, start, params[None], command[None], 1e-3, 5e-4, 1500)[:, 0]
    size = len(dp.DROP_STATE)
    worst_real = worst_complex = worst_amplification = 0.0
    for y in states[::10]:
        jacobian = np.empty((size, size))
        for j in range(size):
            h = 1e-7 * max(abs(y[j]), 1e-3)
            up, down, f_up, f_down = y.copy(), y.copy(), np.empty(size), np.empty(size)
            up[j] += h
            down[j] -= h
            dp.drop_derivatives(up, params, command, f_up)
            dp.drop_derivatives(down, params, command, f_down)
            jacobian[:, j] = (f_up - f_down) / (2.0 * h)
        z = np.linalg.eigvals(jacobian) / dp.drop_stiffness_rate(y, params, command)
        decaying = z[z.real < 0.0]
        real = np.abs(decaying.imag) <= 1e-6 * np.abs(decaying)
        worst_real = max(worst_real, np.max(np.abs(decaying[real]), initial=0.0))
        worst_complex = max(worst_complex, np.max(np.abs(decaying[~real]), initial=0.0))
        worst_amplification = max(worst_amplification, np.max(np.abs(_rk4_amplification(decaying))))
        assert np.all(_rk4_amplification(decaying[real].real) >= 0.0)  # monotone decay of the relaxations
    assert worst_amplification <= 1.0
    assert worst_complex < 1.0
    assert worst_real < 1.0 / dp.RELAXATION_WEIGHT
    assert worst_real > 0.5 / dp.RELAXATION_WEIGHT  # and not grossly above it: sub-steps cost time


def test_spin_up_time_counts_from_touchdown():
    """A free fall onto the ground spins up as a drop that starts at the touchdown speed (within 1 %)."""
    height = units.from_in(18.65)  # 10 ft/s at touchdown
    falling = replace(IN_SERVICE, drop=replace(IN_SERVICE.drop, sink_rate=0.0, drop_height=height))
    falls = simulate.drop_test(falling, t_end=0.5)
    touches = simulate.drop_test(IN_SERVICE, t_end=0.3)
    touchdown = metrics.touchdown_time(falls.time, falls["tire_deflection"])
    assert touchdown == pytest.approx(np.sqrt(2.0 * height / units.STANDARD_GRAVITY), rel=2e-3)
    assert falls.metrics["spin_up_time"] == pytest.approx(touches.metrics["spin_up_time"], rel=0.01)


@pytest.mark.parametrize("config", [presets.F15_DROP_TEST, IN_SERVICE], ids=["v0", "in_service"])
def test_a_free_fall_has_the_figures_of_its_touchdown(config):
    """Dropped from the height of 10 ft/s, the first compression is the one after touchdown: the efficiency and
    the effective exponent are those of the drop that starts at 10 ft/s (within 1e-4). In the free fall the strut
    rests on its stop, its rate ±1e-14 m/s by round-off, which the search from t = 0 took for the stroke maximum
    (efficiency 0, exponent NaN)."""
    height = units.from_in(18.65)
    falls = simulate.drop_test(replace(config, drop=replace(config.drop, sink_rate=0.0, drop_height=height)), t_end=0.8)
    touches = simulate.drop_test(config, t_end=0.6)
    contact = metrics.first_contact(falls["tire_deflection"])
    fall_time = np.sqrt(2.0 * height / units.STANDARD_GRAVITY)
    assert falls.time[contact] == pytest.approx(fall_time, abs=2 * config.time_step)
    end = metrics.first_compression_end(falls["stroke_rate"], contact)
    assert falls["stroke"][end] == pytest.approx(falls.metrics["max_stroke"], rel=1e-4)
    for key in ("efficiency", "effective_exponent"):
        if key in touches.metrics:
            assert falls.metrics[key] == pytest.approx(touches.metrics[key], rel=1e-4)
