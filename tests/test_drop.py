"""The drop test and the lumped-mass test against MODEL.md, energy and a Radau solution."""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st_
from scipy.integrate import solve_ivp

from gear_env import DropParams, StrutParams, metrics, presets, simulate, units
from gear_env.physics import drop as dp
from gear_env.physics import integrate

NOMINAL = presets.F15_DROP_TEST


def test_passive_drop_matches_model_md(passive_drop):
    m = passive_drop.metrics
    assert m["peak_ground_force_W"] == pytest.approx(2.96, abs=0.01)
    assert m["ideal_peak_force"] / m["weight"] == pytest.approx(2.03, abs=0.01)
    assert m["ideal_ratio"] == pytest.approx(1.46, abs=0.01)
    assert not m["bottomed"]
    assert 0.0 < m["max_stroke"] < NOMINAL.strut.max_stroke
    assert 0.5 < m["efficiency"] < 1.0


def test_ideal_peak_force_solves_the_energy_equation():
    for config in (NOMINAL, presets.FAR25_LIMIT_DROP, presets.FAR25_RESERVE_DROP):
        force = metrics.ideal_peak_force(config)
        travel = config.strut.max_stroke + force / config.tire.stiffness
        drop = config.drop
        absorbed = 0.5 * drop.total_mass * drop.touchdown_speed**2 + (1 - drop.lift_ratio) * drop.weight * travel
        assert force * travel == pytest.approx(absorbed, rel=1e-12)


@pytest.mark.parametrize(
    ("config", "reserve", "expected_W"),
    [
        (NOMINAL, 0.0, 2.285),
        (NOMINAL, 0.05, 2.341),
        (presets.FAR25_LIMIT_DROP, 0.0, 1.223),
        (presets.FAR25_RESERVE_DROP, 0.0, 1.706),
    ],
)
def test_flat_force_bound_is_the_tight_bound_of_model_md(config, reserve, expected_W):
    force = metrics.flat_force_bound(config, stroke_reserve=reserve)
    assert force / config.drop.weight == pytest.approx(expected_W, abs=0.0005)
    # It solves F·s_u + F²/(2k_t) = ½(M + m)v_td² + (1 − λ)W·(s_u + F/k_t), and lies above the loose floor.
    drop, k = config.drop, config.tire.stiffness
    usable = config.strut.max_stroke * (1.0 - reserve)
    absorbed = 0.5 * drop.total_mass * drop.touchdown_speed**2 + (1 - drop.lift_ratio) * drop.weight * (
        usable + force / k
    )
    assert force * usable + force**2 / (2.0 * k) == pytest.approx(absorbed, rel=1e-12)
    assert force > metrics.ideal_peak_force(config)


def test_a_drop_with_nothing_to_absorb_has_no_ratio_to_its_floor():
    """Full lift and no sink rate: both floors are 0 N, and the ratios NaN (they divided by zero)."""
    config = replace(NOMINAL, drop=replace(NOMINAL.drop, sink_rate=0.0, lift_ratio=1.0))
    figures = simulate.drop_test(config, t_end=0.2).metrics
    assert metrics.ideal_peak_force(config) == 0.0 and metrics.flat_force_bound(config) == 0.0
    assert math.isnan(figures["ideal_ratio"]) and math.isnan(figures["bound_ratio"])
    assert figures["peak_ground_force"] > 0.0  # the unsprung mass still rests on the tire


def test_flat_force_bound_rejects_a_reserve_outside_0_1():
    for reserve in (-0.1, 1.0, True, float("nan"), "0.05", None):
        with pytest.raises(ValueError, match="stroke_reserve"):
            metrics.flat_force_bound(NOMINAL, stroke_reserve=reserve)


@pytest.mark.parametrize(("height_in", "lift"), [(6.71, 0.0), (18.65, 0.0), (26.85, 0.0), (18.65, 0.5)])
def test_free_fall_reaches_touchdown_speed(height_in, lift):
    """MODEL.md section 3's free falls land at 6, 10 and 12 ft/s; with lift, held during the fall, at
    ``DropParams.touchdown_speed``'s ``√(2·(1 − λ)·g·h)``, which the bounds take the drop's energy from."""
    drop = DropParams(sink_rate=0.0, drop_height=units.from_in(height_in), lift_ratio=lift)
    config = replace(NOMINAL, drop=drop)
    run = simulate.drop_test(config, t_end=0.6)
    deflection = run["tire_deflection"]
    i = int(np.argmax(deflection > 0.0))
    # Interpolate the unsprung speed to the instant of contact.
    w = -deflection[i - 1] / (deflection[i] - deflection[i - 1])
    speed = (1 - w) * run["unsprung_velocity"][i - 1] + w * run["unsprung_velocity"][i]
    expected = {6.71: 6.0, 18.65: 10.0, 26.85: 12.0}[height_in] * math.sqrt(1.0 - lift)
    assert units.to_ft_per_s(speed) == pytest.approx(expected, rel=1e-3)
    assert speed == pytest.approx(drop.touchdown_speed, rel=1e-3)
    # In free fall the strut rests on its extension stop, in equilibrium with the preload; with lift it holds the
    # wheel up to the body's acceleration, (1 - λ)·g, with λ·m·g.
    assert np.all(run["stroke"][:i] < 0.0)
    carried = -lift * drop.unsprung_mass * units.STANDARD_GRAVITY
    np.testing.assert_allclose(run["strut_force"][: i - 1], carried, atol=1.0)


def test_lumped_mass_gas_only_validation_figure():
    strut = StrutParams(orifice_area=1.0, friction_coefficient=0.0, max_stroke=units.from_in(20.0))
    run = simulate.lumped_mass(strut, units.from_lb(10_000.0), units.from_ft_per_s(10.0), lift_ratio=1.0, duration=1.0)
    assert units.to_in(run.metrics["max_stroke"]) == pytest.approx(16.80, rel=5e-3)
    assert units.to_lbf(run.metrics["peak_strut_force"]) == pytest.approx(30_683.0, rel=5e-3)
    # Nothing dissipates: it rebounds to full extension.
    assert run["stroke"][-1] < 0.5 * run.metrics["max_stroke"]
    assert np.min(run["stroke_rate"]) < -0.9 * units.from_ft_per_s(10.0)


@pytest.mark.parametrize("mass", [1.0, 5.0, 50.0])
def test_a_light_lumped_mass_stays_stable_on_its_extension_stop(mass):
    """The preload drives a light mass into the extension stop, whose rate (about 1e5 1/s at 5 kg) the sub-step
    rule did not count: RK4 diverged. Counted, it rests there as a much finer step has it (1e-6 s: -0.222 mm)."""
    run = simulate.lumped_mass(StrutParams(), mass, 0.0, duration=0.05)
    fine = simulate.lumped_mass(StrutParams(), mass, 0.0, duration=0.05, max_substep=1e-6)
    assert np.all(np.isfinite(run["stroke"]))
    assert run["stroke"].min() == pytest.approx(fine["stroke"].min(), rel=1e-3)
    assert run["stroke"].min() < 0.0  # on the stop


def test_dual_friction_settles_at_static_equilibrium_single_does_not():
    mass, sink = units.from_lb(10_000.0), units.from_ft_per_s(10.0)
    dual = simulate.lumped_mass(StrutParams(friction_model="dual"), mass, sink, duration=6.0)
    single = simulate.lumped_mass(StrutParams(friction_model="single"), mass, sink, duration=6.0)
    static = dual.metrics["static_stroke"]
    assert dual.metrics["final_stroke"] == pytest.approx(static, abs=1e-4)
    # Coulomb friction proportional to the gas force sticks the strut away from equilibrium.
    assert abs(single.metrics["final_stroke"] - static) > 5e-3


def test_ground_force_settles_at_the_weight_without_lift():
    run = simulate.drop_test(NOMINAL, t_end=5.0)
    last_half_second = slice(-500, None)
    assert run["ground_force"][last_half_second] == pytest.approx(NOMINAL.drop.weight, rel=3e-3)
    assert run.metrics["settling_time"] < 2.0
    # The gas pressure returns to the static pressure: 10,000 lbf on 6.667 in² is 1500 psi.
    assert units.to_psi(run["gas_pressure"][-1]) == pytest.approx(1500.0, rel=3e-3)


#: ``(config, orifice, bound)``: the bound on the residual over the energy put in is about ten times the
#: integration's own (2.5e-9, 1.4e-7, 4.0e-4, 1.4e-5, 2.9e-4), so that leaving out a term of the balance fails
#: where it matters: the end stops' work is 8.5e-5, 9.0e-5, 1.6e-2, 2.5e-3 and 1.2e-4 of it, the tire's damping
#: 2.3e-2 in the last case.
ENERGY_CASES = {
    "passive": (NOMINAL, None, 3e-8),
    "smallest orifice": (NOMINAL, NOMINAL.strut.orifice_area_min, 2e-6),
    "largest orifice, bottoming": (NOMINAL, NOMINAL.strut.orifice_area_max, 4e-3),
    "FAR 25 reserve with lift": (presets.FAR25_RESERVE_DROP, None, 2e-4),
    "free fall, single friction, damped tire": (
        replace(
            NOMINAL,
            strut=StrutParams(friction_model="single"),
            tire=replace(NOMINAL.tire, damping=2000.0),
            drop=DropParams(drop_height=units.from_in(6.0)),
        ),
        None,
        3e-3,
    ),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_energy_balance_at_every_step(case):
    config, orifice, bound = ENERGY_CASES[case]
    run = simulate.drop_test(config, orifice=orifice)
    drop = config.drop
    # Energy put in so far: initial kinetic energy, gas preload energy is zero at s≈0,
    # plus the net work of gravity and lift along the path.
    work = (drop.sprung_mass * units.STANDARD_GRAVITY - drop.lift_ratio * drop.weight) * (
        run["sprung_position"] - run["sprung_position"][0]
    ) + drop.unsprung_mass * units.STANDARD_GRAVITY * (run["unsprung_position"] - run["unsprung_position"][0])
    energy_in = 0.5 * drop.total_mass * drop.sink_rate**2 + np.maximum(work, 0.0)
    assert np.all(np.abs(run["energy_residual"]) <= 0.005 * energy_in)  # MODEL.md's 0.5 %
    assert np.all(np.abs(run["energy_residual"]) <= bound * energy_in)
    if orifice == NOMINAL.strut.orifice_area_max:
        assert run.metrics["bottomed"]


def _radau_drop(config, area, t_end):
    params = dp.pack_drop(config)
    command = np.array([area])

    def rhs(t, y):
        out = np.empty_like(y)
        dp.drop_derivatives(y, params, command, out)
        return out

    y0 = dp.drop_initial_state(config, area)
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="Radau", rtol=1e-9, atol=1e-12, max_step=5e-4)
    states = sol.y.T
    stroke, *_, tire = dp.drop_forces(states, params, np.broadcast_to(command, (len(states), 1)))
    return tire.max(), stroke.max()


@pytest.mark.parametrize("area_in2", [0.02, 0.04, 0.085, 0.2, 0.4])
def test_rk4_matches_radau_across_the_orifice_range(area_in2):
    area = units.from_in2(area_in2)
    t_end = 0.6  # past the peak stroke for every area
    run = simulate.drop_test(NOMINAL, orifice=area, t_end=t_end)
    peak_ground, max_stroke = _radau_drop(NOMINAL, area, t_end)
    # The contract is 0.5 % (issue 18); measured, at most 1.9e-5 on the peak and 3.7e-5 on the stroke (0.02 in²),
    # so the test holds RK4 to 3e-4 (8 to 16 times those): a loss of accuracy shows long before the contract is at
    # risk.
    assert run.metrics["peak_ground_force"] == pytest.approx(peak_ground, rel=3e-4)
    assert run.metrics["max_stroke"] == pytest.approx(max_stroke, rel=3e-4)
    if area_in2 >= 0.2:
        assert run.metrics["bottomed"], "the end stop must be engaged in the wide-orifice cases"


def test_stiff_switch_to_smallest_orifice_stays_stable():
    """An ideal valve slammed shut at full stroke rate: the sub-steps grow, the result stays accurate."""
    config = replace(NOMINAL, strut=replace(NOMINAL.strut, valve_time_constant=0.0))
    small, large = config.strut.orifice_area_min, config.strut.orifice_area_max
    switch = 0.04
    run = simulate.drop_test(config, orifice=lambda t, s: large if t < switch - 1e-9 else small, t_end=0.3)
    params = dp.pack_drop(config)
    state = dp.drop_initial_state(config, large)

    def rhs_for(area):
        def rhs(t, y):
            out = np.empty_like(y)
            dp.drop_derivatives(y, params, np.array([area]), out)
            return out

        return rhs

    first = solve_ivp(rhs_for(large), (0, switch), state, method="Radau", rtol=1e-9, atol=1e-12, max_step=5e-4)
    second = solve_ivp(
        rhs_for(small), (switch, 0.3), first.y[:, -1], method="Radau", rtol=1e-9, atol=1e-12, max_step=5e-4
    )
    states = np.concatenate([first.y.T, second.y.T])
    areas = np.concatenate([np.full(first.t.size, large), np.full(second.t.size, small)])[:, None]
    *_, tire = dp.drop_forces(states, params, areas)
    assert run.metrics["peak_ground_force"] == pytest.approx(tire.max(), rel=5e-3)
    # The stability bound, not the accuracy bound, sets the sub-steps right after the switch.
    i = int(round(switch / config.time_step))
    state_at_switch = np.stack([run[n][i] for n in ("sprung_position", "sprung_velocity")])
    batch_state = dp.drop_initial_state(config, small)[None]
    batch_state[0, [dp.Z1, dp.V1, dp.Z2, dp.V2]] = (
        *state_at_switch,
        run["unsprung_position"][i],
        run["unsprung_velocity"][i],
    )
    steps = integrate.advance(
        integrate.DROP_TEST, batch_state, params[None], np.array([[small]]), config.time_step, config.max_substep
    )
    assert steps > round(config.time_step / config.max_substep)


def test_batch_equals_single_runs():
    configs = [NOMINAL, presets.FAR25_LIMIT_DROP, replace(NOMINAL, drop=DropParams(sink_rate=2.0))]
    batch = simulate.drop_tests(configs)
    for config, run in zip(configs, batch, strict=True):
        single = simulate.drop_test(config)
        np.testing.assert_array_equal(run["ground_force"], single["ground_force"])
        assert run.metrics == single.metrics


def test_batch_rejects_mixed_time_steps():
    with pytest.raises(ValueError, match="time_step"):
        simulate.drop_tests([NOMINAL, replace(NOMINAL, time_step=5e-4)])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"t_end": math.inf}, "t_end must be a finite number"),
        ({"t_end": "0.1"}, "t_end must be a finite number"),
        ({"t_end": True}, "t_end must be a finite number"),
        ({"t_end": 4e-4}, r"t_end must be at least one time_step \(0.001 s\)"),
        ({"orifice": math.inf}, "orifice must be a finite number"),
        ({"orifice": True}, "orifice must be a finite number"),
        ({"orifice": -1e-4}, "orifice must be positive"),
        # A NaN from a schedule was integrated and blamed on the plant at the end.
        (
            {"orifice": lambda t, s: math.nan},
            r"orifice\(t, state\) must return one finite area, or one per drop \(1\), in m²; at t = 0.0 s",
        ),
        ({"orifice": lambda t, s: None}, r"orifice\(t, state\) must return one finite area"),
        ({"orifice": lambda t, s: np.ones(3) * 1e-4}, r"returned .* of shape \(3,\)"),
        ({"orifice": lambda t, s: "wide"}, r"orifice\(t, state\) must return areas \(m²\); at t = 0.0 s"),
    ],
)
def test_drop_test_names_a_bad_argument(kwargs, message):
    with pytest.raises(ValueError, match=message):
        simulate.drop_test(NOMINAL, **kwargs)


def test_drop_test_takes_numbers_as_zero_dimensional_arrays():
    run = simulate.drop_test(NOMINAL, orifice=np.array(5e-5), t_end=np.array(0.01))
    assert run.time[-1] == pytest.approx(0.01) and np.all(run["orifice_area"] == 5e-5)


def test_drop_tests_refuse_what_is_not_a_config():
    with pytest.raises(ValueError, match=r"configs\[1\] must be a DropTestConfig, got 'F-15'"):
        simulate.drop_tests([NOMINAL, "F-15"])


def test_a_trajectory_is_a_mapping_of_its_series_names(passive_drop):
    assert "stroke" in passive_drop and "gas_temperature" not in passive_drop  # a v0 drop has no thermal gas
    assert list(passive_drop) == list(passive_drop.series)


def test_schedule_is_clipped_to_the_valve_range():
    run = simulate.drop_test(NOMINAL, orifice=lambda t, s: 1.0, t_end=0.05)
    assert np.all(run["orifice_command"] == NOMINAL.strut.orifice_area_max)


@settings(max_examples=25, deadline=None)
@given(
    sink_rate=st_.floats(0.5, 4.5),
    mass_scale=st_.floats(0.6, 1.4),
    lift_ratio=st_.floats(0.0, 1.0),
    friction=st_.floats(0.0, 0.3),
    area_fraction=st_.floats(0.0, 1.0),
    height=st_.floats(0.0, 0.3),
)
def test_energy_balance_and_finiteness_for_random_admissible_drops(
    sink_rate, mass_scale, lift_ratio, friction, area_fraction, height
):
    # The dual friction model: the single one is discontinuous, see the next test.
    strut = replace(NOMINAL.strut, friction_coefficient=friction)
    drop = replace(
        NOMINAL.drop,
        sink_rate=sink_rate,
        sprung_mass=NOMINAL.drop.sprung_mass * mass_scale,
        lift_ratio=lift_ratio,
        drop_height=height,
    )
    config = replace(NOMINAL, strut=strut, drop=drop)
    area = strut.orifice_area_min + area_fraction * (strut.orifice_area_max - strut.orifice_area_min)
    run = simulate.drop_test(config, orifice=area, t_end=0.8)
    assert all(np.all(np.isfinite(series)) for series in run.series.values())
    energy_scale = 0.5 * drop.total_mass * drop.touchdown_speed**2 + drop.weight * run.metrics["max_stroke"]
    assert np.max(np.abs(run["energy_residual"])) <= 0.005 * energy_scale


def test_single_friction_energy_error_converges_at_first_order():
    """Coulomb friction ``sign(ṡ)`` is discontinuous: once the strut sticks, fixed-step RK4
    chatters across ``ṡ = 0`` and its energy error falls only linearly with the step.

    (Found by the property test above: a light, slow drop on the smallest orifice with
    μ = 0.25 sticks early and accumulates 0.6 % of its energy at the default step.)
    """
    strut = replace(NOMINAL.strut, friction_coefficient=0.25, friction_model="single")
    drop = replace(NOMINAL.drop, sink_rate=1.0, sprung_mass=0.625 * NOMINAL.drop.sprung_mass)
    errors = []
    for max_substep in (5e-4, 1e-4):
        config = replace(NOMINAL, strut=strut, drop=drop, max_substep=max_substep)
        run = simulate.drop_test(config, orifice=strut.orifice_area_min, t_end=0.8)
        errors.append(np.max(np.abs(run["energy_residual"])))
    assert errors[0] / errors[1] == pytest.approx(5.0, rel=0.25)
    dual = replace(NOMINAL, strut=replace(strut, friction_model="dual"), drop=drop)
    assert np.max(np.abs(simulate.drop_test(dual, orifice=strut.orifice_area_min, t_end=0.8)["energy_residual"])) < 1e-3


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda s: simulate.lumped_mass(s, 0.0, 3.0), "mass"),
        (lambda s: simulate.lumped_mass(s, 4000.0, 3.0, orifice_area=-1e-4), "orifice_area"),
        (lambda s: simulate.lumped_mass(s, 4000.0, 3.0, lift_ratio=5.0), "lift_ratio"),
        (lambda s: simulate.lumped_mass(s, 4000.0, 3.0, time_step=0.0), "time_step"),
        (lambda s: simulate.constant_velocity(s, math.inf), "stroke_rate"),
        (lambda s: simulate.constant_velocity(s, 1.0, orifice_area=math.nan), "orifice_area"),
        (lambda s: simulate.constant_velocity(s, 1.0, n_points=1), "n_points"),
        (lambda s: simulate.static_stroke(s, 1e5, -1.0), "ambient_temperature"),
        (lambda s: simulate.static_stroke(s, math.nan), "load"),
        (lambda s: simulate.lumped_mass(s, 4000.0, 3.0, duration=0.001), "duration must be at least one time_step"),
        (lambda s: simulate.lumped_mass("strut", 4000.0, 3.0), "strut must be a StrutParams"),
        (lambda s: simulate.constant_velocity("strut", 1.0), "strut must be a StrutParams"),
    ],
)
def test_strut_conditions_name_a_bad_argument(call, field):
    # Before: a ZeroDivisionError from inside a kernel, a NaN or complex result, or a silent run.
    with pytest.raises(ValueError, match=field):
        call(StrutParams())
