"""Forces of the oleo-pneumatic strut (MODEL.md section 1).

Stroke ``s`` (m) is positive in compression and zero fully extended; every
force is the compressive force between the two ends of the strut (N).  Each
component is a function of its own so that tests, figures and controllers can
use it alone; :func:`strut_force` adds them up from a packed parameter vector
whose first entries follow :data:`STRUT_LAYOUT`.

All functions are element-wise: they take scalars or arrays of any matching
shape (a leading batch axis in the environments).
"""

import numpy as np

from gear_env._jit import kernel
from gear_env.params.strut import StrutParams

STRUT_LAYOUT = (
    "piston_area",
    "extended_pressure",
    "extended_volume",
    "polytropic_exponent",
    "hydraulic_area",
    "discharge_coefficient",
    "oil_density",
    "orifice_area",
    "friction_coefficient",
    "friction_cutoff_speed",
    "friction_dual",  # 1.0 for the "dual" friction model, 0.0 for "single"
    "max_stroke",
    "stop_stiffness",
    "stop_damping",
    "orifice_area_min",
    "orifice_area_max",
    "valve_time_constant",
)
(
    PISTON_AREA,
    EXTENDED_PRESSURE,
    EXTENDED_VOLUME,
    POLYTROPIC_EXPONENT,
    HYDRAULIC_AREA,
    DISCHARGE_COEFFICIENT,
    OIL_DENSITY,
    ORIFICE_AREA,
    FRICTION_COEFFICIENT,
    FRICTION_CUTOFF_SPEED,
    FRICTION_DUAL,
    MAX_STROKE,
    STOP_STIFFNESS,
    STOP_DAMPING,
    ORIFICE_AREA_MIN,
    ORIFICE_AREA_MAX,
    VALVE_TIME_CONSTANT,
) = range(len(STRUT_LAYOUT))


def pack_strut(strut: StrutParams) -> np.ndarray:
    """The strut's fields as a float64 vector in :data:`STRUT_LAYOUT` order."""
    values = {name: getattr(strut, name) for name in STRUT_LAYOUT if name != "friction_dual"}
    values["friction_dual"] = 1.0 if strut.friction_model == "dual" else 0.0
    return np.array([values[name] for name in STRUT_LAYOUT], dtype=np.float64)


@kernel
def gas_pressure(stroke, piston_area, extended_pressure, extended_volume, polytropic_exponent):
    """Polytropic gas pressure ``P_ext·(V_ext / (V_ext − A_a·s))^n`` (Pa)."""
    return extended_pressure * (extended_volume / (extended_volume - piston_area * stroke)) ** polytropic_exponent


@kernel
def gas_force(stroke, piston_area, extended_pressure, extended_volume, polytropic_exponent):
    """Gas spring force ``P_gas(s)·A_a`` (N)."""
    return piston_area * gas_pressure(stroke, piston_area, extended_pressure, extended_volume, polytropic_exponent)


def gas_energy(stroke, piston_area, extended_pressure, extended_volume, polytropic_exponent):
    """Work done on the gas from full extension to ``stroke``, ``∫F_gas ds`` (J).

    Closed form of the polytropic integral, ``P·V·ln(r)·(r^(n−1) − 1)/((n−1)·ln r)``
    with ``r = V_ext/(V_ext − A_a·s)``, written with ``expm1`` so that it is exact
    at the isothermal ``n = 1`` too.  Used by the energy balance, not by the
    integrator.
    """
    log_ratio = np.log(extended_volume / (extended_volume - piston_area * np.asarray(stroke, dtype=float)))
    x = (np.asarray(polytropic_exponent, dtype=float) - 1.0) * log_ratio
    with np.errstate(invalid="ignore", divide="ignore"):
        relative = np.where(np.abs(x) < 1e-12, 1.0 + 0.5 * x, np.expm1(x) / x)
    return extended_pressure * extended_volume * log_ratio * relative


@kernel
def orifice_damping_coefficient(orifice_area, hydraulic_area, oil_density, discharge_coefficient):
    """``ρ·A_h³ / (2·C_d²·A_o²)`` (N·s²/m²), so that ``F_hyd = coefficient·ṡ·|ṡ|``."""
    return oil_density * hydraulic_area**3 / (2.0 * discharge_coefficient**2 * orifice_area**2)


@kernel
def orifice_force(stroke_rate, orifice_area, hydraulic_area, oil_density, discharge_coefficient):
    """Hydraulic damping through the orifice, quadratic in the stroke rate (N)."""
    coefficient = orifice_damping_coefficient(orifice_area, hydraulic_area, oil_density, discharge_coefficient)
    return coefficient * stroke_rate * np.abs(stroke_rate)


@kernel
def single_friction_force(stroke_rate, gas_force, friction_coefficient):
    """The paper's first seal friction: Coulomb, ``μ_f·F_gas·sign(ṡ)`` (N)."""
    return friction_coefficient * gas_force * np.sign(stroke_rate)


@kernel
def dual_friction_force(stroke_rate, gas_force, friction_coefficient, cutoff_speed):
    """The paper's better seal friction: Coulomb above ``v_c``, viscous below (N)."""
    return friction_coefficient * gas_force * np.minimum(1.0, np.maximum(-1.0, stroke_rate / cutoff_speed))


@kernel
def friction_force(stroke_rate, gas_force, friction_coefficient, cutoff_speed, friction_dual):
    """Seal friction of either model; ``friction_dual`` is 1 for "dual", 0 for "single" (N)."""
    dual = dual_friction_force(stroke_rate, gas_force, friction_coefficient, cutoff_speed)
    single = single_friction_force(stroke_rate, gas_force, friction_coefficient)
    return friction_dual * dual + (1.0 - friction_dual) * single


@kernel
def stop_force(stroke, stroke_rate, max_stroke, stop_stiffness, stop_damping):
    """End stops as stiff spring-dampers that only push (N).

    Below full extension the extension stop pulls the strut closed (tension,
    ``min(0, ·)``); beyond ``max_stroke`` the bottoming stop pushes it open
    (compression, ``max(0, ·)``).  The paper had no extension stop and saw its
    stroke go negative before touchdown.
    """
    extension = np.minimum(0.0, stop_stiffness * stroke + stop_damping * stroke_rate) * (stroke < 0.0)
    bottoming = np.maximum(0.0, stop_stiffness * (stroke - max_stroke) + stop_damping * stroke_rate) * (
        stroke > max_stroke
    )
    return extension + bottoming


@kernel
def strut_forces(stroke, stroke_rate, orifice_area, strut):
    """The four components ``(F_gas, F_hyd, F_fric, F_stop)`` (N).

    ``strut`` is a packed vector (or a batch of them, leading axis) whose first
    entries follow :data:`STRUT_LAYOUT`; ``orifice_area`` is an input so that a
    controller can change it every step.
    """
    gas = gas_force(
        stroke,
        strut[..., PISTON_AREA],
        strut[..., EXTENDED_PRESSURE],
        strut[..., EXTENDED_VOLUME],
        strut[..., POLYTROPIC_EXPONENT],
    )
    hydraulic = orifice_force(
        stroke_rate,
        orifice_area,
        strut[..., HYDRAULIC_AREA],
        strut[..., OIL_DENSITY],
        strut[..., DISCHARGE_COEFFICIENT],
    )
    friction = friction_force(
        stroke_rate,
        gas,
        strut[..., FRICTION_COEFFICIENT],
        strut[..., FRICTION_CUTOFF_SPEED],
        strut[..., FRICTION_DUAL],
    )
    stop = stop_force(stroke, stroke_rate, strut[..., MAX_STROKE], strut[..., STOP_STIFFNESS], strut[..., STOP_DAMPING])
    return gas, hydraulic, friction, stop


@kernel
def strut_force(stroke, stroke_rate, orifice_area, strut):
    """``F_strut = F_gas + F_hyd + F_fric + F_stop`` (N)."""
    gas, hydraulic, friction, stop = strut_forces(stroke, stroke_rate, orifice_area, strut)
    return gas + hydraulic + friction + stop


@kernel
def orifice_stiffness_rate(stroke_rate, orifice_area, strut, reduced_mass):
    """Largest eigenvalue magnitude (1/s) of the orifice damping on ``reduced_mass``.

    ``∂F_hyd/∂ṡ = 2·coefficient·|ṡ|``; the integrator sizes its sub-steps from
    it so that RK4 stays stable at the smallest admissible orifice.
    """
    coefficient = orifice_damping_coefficient(
        orifice_area, strut[..., HYDRAULIC_AREA], strut[..., OIL_DENSITY], strut[..., DISCHARGE_COEFFICIENT]
    )
    return 2.0 * coefficient * np.abs(stroke_rate) / reduced_mass
