"""Forces of the oleo-pneumatic strut (MODEL.md section 1, in service section 8).

Stroke ``s`` (m) is positive in compression and zero fully extended; every
force is the compressive force between the two ends of the strut (N).  Each
component is a function of its own so that tests, figures and controllers can
use it alone; :func:`strut_force` adds them up from a packed parameter vector
whose first entries follow :data:`STRUT_LAYOUT`.

All functions are element-wise: they take scalars or arrays of any matching
shape (a leading batch axis in the environments).

The in-service terms (MODEL.md 8.1–8.5) are entries of the same vector whose
packed defaults make them vanish exactly: a branch (``np.where``) that selects
the v0 value, or ``0.0`` added, so that at the defaults the arithmetic of v0 is
unchanged bit for bit.  Packed slots that hold ``0.0`` for a field that is
``None`` ("off") are marked in :data:`STRUT_LAYOUT`.
"""

import numpy as np

from gear_env._jit import inline_kernel, kernel
from gear_env.params.strut import StrutParams
from gear_env.physics._select import lazy_select, select, zero

#: Names of the packed strut entries, in order.  Two of them hold the gas's state of charge on the day, not the
#: field of the same name: ``extended_pressure`` is ``P_0 = P_ext·(T_a/T_s)`` and ``extended_volume`` is
#: ``V_g = V_ext + ΔV`` (MODEL.md 8.3; exactly ``P_ext`` and ``V_ext`` at the defaults).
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
    # In service (MODEL.md section 8), appended so that the entries above keep their indices.
    "rebound_orifice_area",  # 8.1; 0.0 = None: the controlled area both ways
    "thermal_time_constant",  # 8.2; 0.0 = None: the fixed polytropic exponent
    "heat_capacity_ratio",  # 8.2, γ
    "ambient_temperature",  # 8.2/8.3, T_a (K): the wall's temperature and the reference of P_0
    "valve_rate_limit",  # 8.4; 0.0 = None: no rate limit
    "bearing_friction",  # 8.5, μ_b
    "axle_to_bearing",  # 8.5, ℓ_0 (m), None resolved to max_stroke + 0.15 m
    "bearing_separation",  # 8.5, b_0 (m)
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
    REBOUND_ORIFICE_AREA,
    THERMAL_TIME_CONSTANT,
    HEAT_CAPACITY_RATIO,
    AMBIENT_TEMPERATURE,
    VALVE_RATE_LIMIT,
    BEARING_FRICTION,
    AXLE_TO_BEARING,
    BEARING_SEPARATION,
) = range(len(STRUT_LAYOUT))

#: Packed ``0.0`` of the fields whose ``None`` means "off".
_OFF_WHEN_NONE = ("rebound_orifice_area", "thermal_time_constant", "valve_rate_limit")


def pack_strut(strut: StrutParams, ambient_temperature: float | None = None) -> np.ndarray:
    """The strut's fields as a float64 vector in :data:`STRUT_LAYOUT` order.

    ``ambient_temperature`` (K) is the day's ``T_a`` (``drop.ambient_temperature`` in a drop test);
    ``None`` is the service temperature, as for the strut on its own.
    """
    temperature = strut.service_temperature if ambient_temperature is None else ambient_temperature
    skip = ("friction_dual", "extended_pressure", "extended_volume", "ambient_temperature", "axle_to_bearing")
    values = {name: getattr(strut, name) for name in STRUT_LAYOUT if name not in skip}
    values["friction_dual"] = 1.0 if strut.friction_model == "dual" else 0.0
    values["extended_pressure"] = strut.charged_pressure(ambient_temperature)
    values["extended_volume"] = strut.gas_volume
    values["ambient_temperature"] = temperature
    values["axle_to_bearing"] = strut.lower_bearing_distance
    for name in _OFF_WHEN_NONE:
        if values[name] is None:
            values[name] = 0.0
    return np.array([values[name] for name in STRUT_LAYOUT], dtype=np.float64)


@inline_kernel
def gas_pressure(stroke, piston_area, extended_pressure, extended_volume, polytropic_exponent):
    """Polytropic gas pressure ``P_ext·(V_ext / (V_ext − A_a·s))^n`` (Pa)."""
    return extended_pressure * (extended_volume / (extended_volume - piston_area * stroke)) ** polytropic_exponent


@inline_kernel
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


def thermal_gas_energy(temperature, piston_area, extended_pressure, extended_volume, heat_capacity_ratio, ambient):
    """Internal energy of the thermal gas above its start, ``C·(T − T_a)`` (J), ``C = P_0·V_g/((γ − 1)·T_a)``.

    ``C`` is the gas's heat capacity at constant volume (``m·c_v``).  Used by the energy balance.
    """
    capacity = extended_pressure * extended_volume / ((heat_capacity_ratio - 1.0) * ambient)
    return capacity * (np.asarray(temperature, dtype=float) - ambient)


@inline_kernel
def gas_volume(stroke, strut):
    """``V = V_g − A_a·s``, the gas volume at ``stroke`` (m³)."""
    return strut[..., EXTENDED_VOLUME] - strut[..., PISTON_AREA] * stroke


@inline_kernel
def polytropic_gas_force(stroke, gas_temperature, strut):
    """:func:`gas_force` of the packed ``strut`` (``P_0``, ``V_g``), v0's gas; ``gas_temperature`` unused (N)."""
    return gas_force(
        stroke,
        strut[..., PISTON_AREA],
        strut[..., EXTENDED_PRESSURE],
        strut[..., EXTENDED_VOLUME],
        strut[..., POLYTROPIC_EXPONENT],
    )


@inline_kernel
def thermal_gas_force(stroke, gas_temperature, strut):
    """The thermal gas's force ``A_a·P_0·(V_g/V)·(T/T_a)`` (N), MODEL.md 8.2."""
    area = strut[..., PISTON_AREA]
    volume = strut[..., EXTENDED_VOLUME]
    return (
        area
        * strut[..., EXTENDED_PRESSURE]
        * (volume / (volume - area * stroke))
        * (gas_temperature / strut[..., AMBIENT_TEMPERATURE])
    )


_gas_force_of_model = lazy_select(thermal_gas_force, polytropic_gas_force)


@inline_kernel
def thermal_time_constant(strut):
    """``τ_th`` (s), or 1 where it is packed 0 (the polytropic gas), so that the thermal terms never divide by zero
    when :func:`~gear_env.physics._select.lazy_select` evaluates both branches (arrays)."""
    tau = strut[..., THERMAL_TIME_CONSTANT]
    return select(tau > 0.0, tau, 1.0)


@inline_kernel
def thermal_temperature_rate(stroke, stroke_rate, gas_temperature, strut):
    """``dT/dt = (γ − 1)·T·A_a·ṡ/V + (T_a − T)/τ_th`` (K/s) of the thermal gas."""
    compression = (strut[..., HEAT_CAPACITY_RATIO] - 1.0) * gas_temperature * strut[..., PISTON_AREA] * stroke_rate
    exchange = (strut[..., AMBIENT_TEMPERATURE] - gas_temperature) / thermal_time_constant(strut)
    return compression / gas_volume(stroke, strut) + exchange


_temperature_rate_of_model = lazy_select(thermal_temperature_rate, zero)


@inline_kernel
def gas_temperature_rate(stroke, stroke_rate, gas_temperature, strut):
    """:func:`thermal_temperature_rate` for the thermal gas; 0 for the polytropic one (K/s)."""
    return _temperature_rate_of_model(strut[..., THERMAL_TIME_CONSTANT], stroke, stroke_rate, gas_temperature, strut)


@inline_kernel
def thermal_heat_rate(gas_temperature, strut):
    """Heat the thermal gas gives the wall, ``C·(T − T_a)/τ_th`` (W), ``C = P_0·V_g/((γ − 1)·T_a)``.

    ``C`` is the gas's heat capacity at constant volume; it equals MODEL.md's ``P·V/((γ − 1)·T)``
    at every state (the gas mass is fixed).
    """
    ambient = strut[..., AMBIENT_TEMPERATURE]
    capacity = (
        strut[..., EXTENDED_PRESSURE]
        * strut[..., EXTENDED_VOLUME]
        / ((strut[..., HEAT_CAPACITY_RATIO] - 1.0) * ambient)
    )
    return capacity * (gas_temperature - ambient) / thermal_time_constant(strut)


_heat_rate_of_model = lazy_select(thermal_heat_rate, zero)


@inline_kernel
def gas_heat_rate(gas_temperature, strut):
    """:func:`thermal_heat_rate` for the thermal gas; 0 for the polytropic one (W)."""
    return _heat_rate_of_model(strut[..., THERMAL_TIME_CONSTANT], gas_temperature, strut)


@inline_kernel
def orifice_damping_coefficient(orifice_area, hydraulic_area, oil_density, discharge_coefficient):
    """``ρ·A_h³ / (2·C_d²·A_o²)`` (N·s²/m²), so that ``F_hyd = coefficient·ṡ·|ṡ|``."""
    return oil_density * hydraulic_area**3 / (2.0 * discharge_coefficient**2 * orifice_area**2)


@inline_kernel
def orifice_force(stroke_rate, orifice_area, hydraulic_area, oil_density, discharge_coefficient):
    """Hydraulic damping through the orifice, quadratic in the stroke rate (N)."""
    coefficient = orifice_damping_coefficient(orifice_area, hydraulic_area, oil_density, discharge_coefficient)
    return coefficient * stroke_rate * np.abs(stroke_rate)


@inline_kernel
def single_friction_force(stroke_rate, gas_force, friction_coefficient):
    """The paper's first seal friction: Coulomb, ``μ_f·F_gas·sign(ṡ)`` (N)."""
    return friction_coefficient * gas_force * np.sign(stroke_rate)


@inline_kernel
def dual_friction_force(stroke_rate, gas_force, friction_coefficient, cutoff_speed):
    """The paper's better seal friction: Coulomb above ``v_c``, viscous below (N)."""
    return friction_coefficient * gas_force * np.minimum(1.0, np.maximum(-1.0, stroke_rate / cutoff_speed))


@inline_kernel
def friction_force(stroke_rate, gas_force, friction_coefficient, cutoff_speed, friction_dual):
    """Seal friction of either model; ``friction_dual`` is 1 for "dual", 0 for "single" (N)."""
    dual = dual_friction_force(stroke_rate, gas_force, friction_coefficient, cutoff_speed)
    single = single_friction_force(stroke_rate, gas_force, friction_coefficient)
    return friction_dual * dual + (1.0 - friction_dual) * single


@inline_kernel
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


@inline_kernel
def flow_area(stroke_rate, orifice_area, strut):
    """The orifice the oil passes (m²): the rebound orifice in extension when there is one (MODEL.md 8.1)."""
    rebound = strut[..., REBOUND_ORIFICE_AREA]
    return select((rebound > 0.0) & (stroke_rate < 0.0), rebound, orifice_area)


@inline_kernel
def bearing_loads(stroke, drag_force, strut):
    """``(N_u, N_l)``, the bearing loads of a drag ``F_x`` on the axle (N, MODEL.md 8.5).

    ``N_u = F_x·ℓ/b`` and ``N_l = F_x·(ℓ + b)/b`` with ``ℓ = ℓ_0 − s`` (axle to lower bearing) and
    ``b = b_0 + s`` (bearing separation).
    """
    arm = strut[..., AXLE_TO_BEARING] - stroke
    separation = strut[..., BEARING_SEPARATION] + stroke
    return drag_force * arm / separation, drag_force * (arm + separation) / separation


@inline_kernel
def seal_normal_force(stroke, gas_force, drag_force, strut):
    """``μ_f·F_gas`` (N): what the seal friction is proportional to; without drag the bearings carry nothing,
    exactly v0's law."""
    return strut[..., FRICTION_COEFFICIENT] * gas_force


@inline_kernel
def seal_and_bearing_normal_force(stroke, gas_force, drag_force, strut):
    """``μ_f·F_gas + μ_b·(|N_u| + |N_l|)`` (N): what the seal and bearing friction are proportional to."""
    upper, lower = bearing_loads(stroke, drag_force, strut)
    return strut[..., FRICTION_COEFFICIENT] * gas_force + strut[..., BEARING_FRICTION] * (np.abs(upper) + np.abs(lower))


# Selected by |drag| > 0: with spin-up drag the bearings add their friction (MODEL.md 8.5); without, v0's seal law.
_normal_force_of_drag = lazy_select(seal_and_bearing_normal_force, seal_normal_force)


@inline_kernel
def strut_forces(stroke, stroke_rate, orifice_area, strut, gas_temperature, drag_force):
    """The four components ``(F_gas, F_hyd, F_fric, F_stop)`` (N).

    ``strut`` is a packed vector (or a batch of them, leading axis) whose first
    entries follow :data:`STRUT_LAYOUT`; ``orifice_area`` is an input so that a
    controller can change it every step.  ``gas_temperature`` (K) is the thermal
    gas's state (any value for the polytropic gas, which ignores it: pass the packed
    ambient temperature); ``drag_force`` (N, aft on the wheel; 0 without spin-up)
    loads the bearings, whose friction ``F_fric`` includes beside the seal's, with
    the same sign law (MODEL.md 8.5).  In extension a rebound orifice, if packed,
    replaces ``orifice_area`` (8.1).
    """
    # The switched kernels are called directly in the hot paths: a kernel around them costs ~15 ns a call.
    gas = _gas_force_of_model(strut[..., THERMAL_TIME_CONSTANT], stroke, gas_temperature, strut)
    hydraulic = orifice_force(
        stroke_rate,
        flow_area(stroke_rate, orifice_area, strut),
        strut[..., HYDRAULIC_AREA],
        strut[..., OIL_DENSITY],
        strut[..., DISCHARGE_COEFFICIENT],
    )
    # μ_f·F_gas (+ 0.0 without drag) times the sign law: v0's μ_f·F_gas·law, bit for bit.
    friction = friction_force(
        stroke_rate,
        _normal_force_of_drag(np.abs(drag_force), stroke, gas, drag_force, strut),
        1.0,
        strut[..., FRICTION_CUTOFF_SPEED],
        strut[..., FRICTION_DUAL],
    )
    stop = stop_force(stroke, stroke_rate, strut[..., MAX_STROKE], strut[..., STOP_STIFFNESS], strut[..., STOP_DAMPING])
    return gas, hydraulic, friction, stop


@kernel
def strut_force(stroke, stroke_rate, orifice_area, strut, gas_temperature, drag_force):
    """``F_strut = F_gas + F_hyd + F_fric + F_stop`` (N); arguments as :func:`strut_forces`."""
    gas, hydraulic, friction, stop = strut_forces(stroke, stroke_rate, orifice_area, strut, gas_temperature, drag_force)
    return gas + hydraulic + friction + stop


@inline_kernel
def orifice_stiffness_rate(stroke_rate, orifice_area, strut, reduced_mass):
    """Largest eigenvalue magnitude (1/s) of the orifice damping on ``reduced_mass``.

    ``∂F_hyd/∂ṡ = 2·coefficient·|ṡ|``; the integrator sizes its sub-steps from
    it so that RK4 stays stable at the smallest admissible orifice.  ``orifice_area``
    is the area the oil passes (:func:`flow_area`).
    """
    coefficient = orifice_damping_coefficient(
        orifice_area, strut[..., HYDRAULIC_AREA], strut[..., OIL_DENSITY], strut[..., DISCHARGE_COEFFICIENT]
    )
    return 2.0 * coefficient * np.abs(stroke_rate) / reduced_mass


@inline_kernel
def thermal_stiffness_rate(stroke, stroke_rate, strut):
    """Bound (1/s) on the thermal gas's temperature mode, ``1/τ_th + (γ − 1)·A_a·|ṡ|/V``."""
    compression = (strut[..., HEAT_CAPACITY_RATIO] - 1.0) * strut[..., PISTON_AREA] * np.abs(stroke_rate)
    return 1.0 / thermal_time_constant(strut) + compression / gas_volume(stroke, strut)


_stiffness_rate_of_model = lazy_select(thermal_stiffness_rate, zero)


@inline_kernel
def gas_stiffness_rate(stroke, stroke_rate, strut):
    """:func:`thermal_stiffness_rate` for the thermal gas; 0 for the polytropic one (1/s)."""
    return _stiffness_rate_of_model(strut[..., THERMAL_TIME_CONSTANT], stroke, stroke_rate, strut)


#: State of the gas stroked at a constant rate (condition 1 with the thermal gas): stroke (m), temperature (K).
GAS_STROKE_STATE = ("stroke", "gas_temperature")
GAS_STROKE, GAS_STROKE_TEMPERATURE = range(len(GAS_STROKE_STATE))


@kernel
def gas_stroke_derivatives(state, params, command, out):
    """``d(state)/dt`` of the gas stroked at the rate ``command[..., 0]`` (m/s): :data:`GAS_STROKE_STATE`."""
    rate = command[..., 0]
    out[..., GAS_STROKE] = rate
    out[..., GAS_STROKE_TEMPERATURE] = gas_temperature_rate(
        state[..., GAS_STROKE], rate, state[..., GAS_STROKE_TEMPERATURE], params
    )


@kernel
def gas_stroke_stiffness_rate(state, params, command):
    """Fastest rate (1/s) of the stroked gas: its temperature mode."""
    return gas_stiffness_rate(state[..., GAS_STROKE], command[..., 0], params)
