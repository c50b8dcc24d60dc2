from dataclasses import replace

import pytest

from gear_env import DropParams, DropTestConfig, StrutParams, TireParams, presets, units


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
    ],
)
def test_bad_field_raises_naming_field_and_value(make, field, value):
    with pytest.raises(ValueError) as error:
        make()
    assert field in str(error.value)
    assert value in str(error.value)


def test_preload_not_below_static_load_raises():
    # 12,000 lbf of preload on a 10,000 lbf static load: the strut would never compress.
    strut = StrutParams(extended_pressure=units.from_lbf(12_000.0) / StrutParams().piston_area)
    with pytest.raises(ValueError, match="preload.*static load"):
        DropTestConfig(strut=strut)


def test_parameters_are_frozen():
    with pytest.raises(AttributeError):
        StrutParams().piston_area = 1.0
