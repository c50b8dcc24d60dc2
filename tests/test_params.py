from dataclasses import replace

import numpy as np
import pytest

from gear_env import DropParams, DropTestConfig, StrutParams, TireParams, presets, units
from gear_env.params.retraction import RetractionConfig, RetractionGeometry, RetractionLoads


def test_defaults_are_the_papers_strut():
    strut = StrutParams()
    assert units.to_in2(strut.piston_area) == pytest.approx(10_000 / 1500, rel=1e-12)
    assert units.to_psi(strut.extended_pressure) == pytest.approx(750.0, rel=1e-12)
    assert units.to_in3(strut.extended_volume) == pytest.approx(138.67, rel=1e-4)
    assert units.to_lbf(strut.preload) == pytest.approx(5_000.0, rel=1e-12)
    assert units.to_in(strut.max_stroke) == pytest.approx(14.0)
    assert strut.friction_model == "dual"
    drop = DropParams()
    assert units.to_lbf(drop.sprung_mass * units.STANDARD_GRAVITY) == pytest.approx(10_000.0, rel=1e-12)
    assert units.to_ft_per_s(drop.sink_rate) == pytest.approx(10.0)


def test_presets_are_the_certification_cases():
    assert presets.F15_DROP_TEST.drop.lift_ratio == 0.0
    assert presets.FAR25_LIMIT_DROP.drop.lift_ratio == 1.0
    assert units.to_ft_per_s(presets.FAR25_LIMIT_DROP.drop.sink_rate) == pytest.approx(10.0)
    assert units.to_ft_per_s(presets.FAR25_RESERVE_DROP.drop.sink_rate) == pytest.approx(12.0)


def test_replace_revalidates():
    config = replace(presets.F15_DROP_TEST, drop=replace(presets.F15_DROP_TEST.drop, sink_rate=3.6))
    assert config.drop.sink_rate == 3.6
    with pytest.raises(ValueError, match=r"DropParams\.sink_rate.*-1\.0"):
        replace(presets.F15_DROP_TEST.drop, sink_rate=-1.0)


@pytest.mark.parametrize(
    ("make", "field", "value"),
    [
        (lambda: DropParams(sprung_mass=-10.0), "DropParams.sprung_mass", "-10.0"),
        (lambda: DropParams(unsprung_mass=0.0), "DropParams.unsprung_mass", "0.0"),
        (lambda: DropParams(lift_ratio=1.5), "DropParams.lift_ratio", "1.5"),
        (lambda: StrutParams(piston_area=-1e-3), "StrutParams.piston_area", "-0.001"),
        (lambda: StrutParams(max_stroke=0.0), "StrutParams.max_stroke", "0.0"),
        (lambda: StrutParams(max_stroke=0.6), "StrutParams.max_stroke", "0.6"),
        (lambda: StrutParams(friction_model="viscous"), "StrutParams.friction_model", "'viscous'"),
        (lambda: StrutParams(polytropic_exponent=0.8), "StrutParams.polytropic_exponent", "0.8"),
        (lambda: StrutParams(orifice_area_min=1e-3), "StrutParams.orifice_area_min", "0.001"),
        (lambda: StrutParams(oil_density=float("nan")), "StrutParams.oil_density", "nan"),
        (lambda: TireParams(stiffness=-5.0), "TireParams.stiffness", "-5.0"),
        (lambda: DropTestConfig(time_step=0.0), "DropTestConfig.time_step", "0.0"),
        (lambda: DropTestConfig(max_substep=-1e-4), "DropTestConfig.max_substep", "-0.0001"),
        (lambda: DropTestConfig(duration=float("inf")), "DropTestConfig.duration", "inf"),
        # In service (MODEL.md section 8).
        (lambda: StrutParams(rebound_orifice_area=0.0), "StrutParams.rebound_orifice_area", "0.0"),
        (lambda: StrutParams(thermal_time_constant=-0.1), "StrutParams.thermal_time_constant", "-0.1"),
        (lambda: StrutParams(heat_capacity_ratio=1.0), "StrutParams.heat_capacity_ratio", "1.0"),
        (lambda: StrutParams(service_temperature=0.0), "StrutParams.service_temperature", "0.0"),
        (lambda: StrutParams(oil_deficit=-1e-6), "StrutParams.oil_deficit", "-1e-06"),
        (lambda: StrutParams(oil_deficit=0.01), "StrutParams.oil_deficit", "0.01"),  # ≥ V_ext (2.27e-3 m³)
        (lambda: StrutParams(valve_rate_limit=-1.0), "StrutParams.valve_rate_limit", "-1.0"),
        (lambda: StrutParams(valve_rate_limit=0.02, valve_time_constant=0.0), "StrutParams.valve_rate_limit", "0.02"),
        (lambda: StrutParams(fore_aft_frequency=0.0), "StrutParams.fore_aft_frequency", "0.0"),
        (lambda: StrutParams(fore_aft_damping_ratio=-0.1), "StrutParams.fore_aft_damping_ratio", "-0.1"),
        (lambda: StrutParams(bearing_friction=1.5), "StrutParams.bearing_friction", "1.5"),
        (lambda: StrutParams(axle_to_bearing=0.3), "StrutParams.axle_to_bearing", "0.3"),  # inside the stroke
        (lambda: StrutParams(bearing_separation=float("nan")), "StrutParams.bearing_separation", "nan"),
        (lambda: TireParams(rolling_radius=0.0), "TireParams.rolling_radius", "0.0"),
        (lambda: TireParams(wheel_inertia=-0.7), "TireParams.wheel_inertia", "-0.7"),
        (lambda: TireParams(peak_friction=-0.1), "TireParams.peak_friction", "-0.1"),
        (lambda: TireParams(slip_scale=0.0), "TireParams.slip_scale", "0.0"),
        (lambda: DropParams(horizontal_speed=-60.0), "DropParams.horizontal_speed", "-60.0"),
        (lambda: DropParams(ambient_temperature=-40.0), "DropParams.ambient_temperature", "-40.0"),
        # An int beyond a float's range (OverflowError before), and the retraction's table and geometry.
        (lambda: DropParams(sprung_mass=10**400), "DropParams.sprung_mass", "1000000"),
        (
            lambda: RetractionConfig(reference_table=((-0.42, 0.0), (1e3, 2e3))),
            "RetractionConfig.reference_table",
            "-0.42",
        ),
        (
            lambda: RetractionConfig(reference_table=(("0", "0.42"), (1e3, 2e3))),
            "RetractionConfig.reference_table",
            "'0'",
        ),
        (
            lambda: RetractionConfig(reference_table=((0.0, 0.42), (True, True))),
            "RetractionConfig.reference_table",
            "True",
        ),
        (
            lambda: RetractionGeometry(leg_attach_distance=5.0, airframe_attach_x=10.0, airframe_attach_z=5.0),
            "RetractionGeometry.leg_attach_distance",
            "5.0",
        ),
        (lambda: RetractionGeometry(latch=1), "RetractionGeometry.latch", "1"),
    ],
)
def test_bad_field_raises_naming_field_and_value(make, field, value):
    with pytest.raises(ValueError) as error:
        make()
    assert field in str(error.value)
    assert value in str(error.value)


def test_a_flag_may_be_a_numpy_bool_and_is_kept_as_a_python_bool():
    """As the environments' flags (check_flag): ``np.True_`` was refused."""
    assert RetractionGeometry(latch=np.bool_(True)).latch is True
    assert RetractionLoads(piston_weight=np.bool_(False)).piston_weight is False


def test_preload_not_below_static_load_raises():
    # 12,000 lbf of preload on a 10,000 lbf static load: the strut would never compress.
    strut = StrutParams(extended_pressure=units.from_lbf(12_000.0) / StrutParams().piston_area)
    with pytest.raises(ValueError, match="preload.*static load"):
        DropTestConfig(strut=strut)


def test_preload_at_the_ambient_temperature_must_stay_below_the_static_load():
    # 8,800 lbf charged at 15 °C is 9,869 lbf at 50 °C, 10,175 lbf at 60 °C: above the 10,000 lbf static load.
    strut = StrutParams(extended_pressure=units.from_lbf(8_800.0) / StrutParams().piston_area)
    DropTestConfig(strut=strut, drop=DropParams(ambient_temperature=323.15))
    with pytest.raises(ValueError, match="preload.*333.15 K.*static load"):
        DropTestConfig(strut=strut, drop=DropParams(ambient_temperature=333.15))


def test_in_service_defaults_are_v0_and_the_presets_turn_them_on():
    from gear_env.params.drop import IN_SERVICE_FIELDS

    assert not presets.F15_DROP_TEST.in_service
    strut = StrutParams()
    assert strut.gas_volume == strut.extended_volume and strut.charged_pressure(288.15) == strut.extended_pressure
    assert strut.lower_bearing_distance == strut.max_stroke + 0.15
    for config in (
        presets.F15_IN_SERVICE_DROP,
        presets.IN_SERVICE_FAR25_LIMIT_DROP,
        presets.IN_SERVICE_FAR25_RESERVE_DROP,
    ):
        assert config.in_service
        assert units.to_in2(config.strut.rebound_orifice_area) == pytest.approx(0.035)
        assert config.strut.thermal_time_constant == presets.IN_SERVICE_THERMAL_TIME_CONSTANT
        assert config.strut.valve_rate_limit == pytest.approx(0.0245, rel=1e-3)
        assert config.drop.horizontal_speed == 60.0
        assert config.drop.ambient_temperature == 288.15 and config.strut.oil_deficit == 0.0
    assert presets.IN_SERVICE_FAR25_LIMIT_DROP.drop.lift_ratio == 1.0
    assert units.to_ft_per_s(presets.IN_SERVICE_FAR25_RESERVE_DROP.drop.sink_rate) == pytest.approx(12.0)
    # Every in-service field is a real field, and a single one off its default turns the in-service physics on.
    for group, names in IN_SERVICE_FIELDS.items():
        params = getattr(presets.F15_DROP_TEST, group)
        for name in names:
            assert hasattr(params, name)
    assert replace(presets.F15_DROP_TEST, tire=TireParams(slip_scale=0.1)).in_service


def test_parameters_are_frozen():
    with pytest.raises(AttributeError):
        StrutParams().piston_area = 1.0
