import math

import pytest

from gear_env import units


@pytest.mark.parametrize(
    ("to_si", "from_si", "value"),
    [
        (units.from_lbf, units.to_lbf, 10_000.0),
        (units.from_in, units.to_in, 14.0),
        (units.from_in2, units.to_in2, 0.085),
        (units.from_in3, units.to_in3, 138.7),
        (units.from_psi, units.to_psi, 1500.0),
        (units.from_lb, units.to_lb, 200.0),
        (units.from_ft_per_s, units.to_ft_per_s, 10.0),
    ],
)
def test_round_trip(to_si, from_si, value):
    assert from_si(to_si(value)) == pytest.approx(value, rel=1e-15)


def test_exact_factors():
    assert units.from_lbf(1.0) == 4.4482216152605
    assert units.from_in(1.0) == 0.0254
    assert units.from_psi(1.0) == 6894.757293168
    assert units.from_lb(1.0) == 0.45359237
    # psi is lbf per square inch: the three factors agree.
    assert units.from_psi(1.0) == pytest.approx(units.from_lbf(1.0) / units.from_in2(1.0), rel=1e-12)
    assert units.from_ft_per_s(1.0) == pytest.approx(0.3048, rel=1e-15)


@pytest.mark.parametrize(("height_in", "speed_ft_s"), [(6.71, 6.0), (18.65, 10.0), (26.85, 12.0)])
def test_free_fall_heights_of_model_md(height_in, speed_ft_s):
    speed = math.sqrt(2.0 * units.STANDARD_GRAVITY * units.from_in(height_in))
    assert units.to_ft_per_s(speed) == pytest.approx(speed_ft_s, rel=1e-3)
