"""Exact conversions between the paper's US customary units and SI.

The code works in SI everywhere (m, s, kg, N, Pa, m², m³).  The paper works in
lbf, in, psi and lb; these factors are the exact definitions (``PSI`` and
``FOOT`` to within the rounding their comments explain), so a round trip
``to_x(from_x(v))`` is exact up to floating-point rounding.

>>> from gear_env import units
>>> round(units.from_psi(1500.0) / 1e6, 3)  # MPa
10.342
>>> round(units.to_ft_per_s(units.from_ft_per_s(10.0)), 12)
10.0
"""

STANDARD_GRAVITY = 9.80665  # m/s², exact by definition

LBF = 4.4482216152605  # N
INCH = 0.0254  # m
# 12·INCH is one unit in the last place below 0.3048; kept, as the v0 results were recorded with it (a 10 ft/s
# sink rate of 3.0479999999999996 m/s), and they reproduce bit for bit.
FOOT = 12.0 * INCH  # m
# The value MODEL.md and the standards tables print, 5.2e-14 below LBF / INCH**2 (6894.757293168361); kept, as
# the v0 results were recorded with it and reproduce bit for bit.
PSI = 6894.757293168  # Pa (lbf/in²)
POUND_MASS = 0.45359237  # kg
SQUARE_INCH = INCH**2  # m²
CUBIC_INCH = INCH**3  # m³
LBF_PER_INCH = LBF / INCH  # N/m


def from_lbf(force):
    """Force in lbf to N."""
    return force * LBF


def to_lbf(force):
    """Force in N to lbf."""
    return force / LBF


def from_in(length):
    """Length in inches to m."""
    return length * INCH


def to_in(length):
    """Length in m to inches."""
    return length / INCH


def from_in2(area):
    """Area in in² to m²."""
    return area * SQUARE_INCH


def to_in2(area):
    """Area in m² to in²."""
    return area / SQUARE_INCH


def from_in3(volume):
    """Volume in in³ to m³."""
    return volume * CUBIC_INCH


def to_in3(volume):
    """Volume in m³ to in³."""
    return volume / CUBIC_INCH


def from_psi(pressure):
    """Pressure in psi to Pa."""
    return pressure * PSI


def to_psi(pressure):
    """Pressure in Pa to psi."""
    return pressure / PSI


def from_lb(mass):
    """Mass in pounds (lb) to kg."""
    return mass * POUND_MASS


def to_lb(mass):
    """Mass in kg to pounds (lb)."""
    return mass / POUND_MASS


def from_ft_per_s(speed):
    """Speed in ft/s to m/s."""
    return speed * FOOT


def to_ft_per_s(speed):
    """Speed in m/s to ft/s."""
    return speed / FOOT


def from_in_per_s(speed):
    """Speed in in/s to m/s."""
    return speed * INCH


def from_lbf_per_in(stiffness):
    """Stiffness in lbf/in to N/m."""
    return stiffness * LBF_PER_INCH
