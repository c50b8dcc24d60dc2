"""The two-mass drop test (MODEL.md section 3, in service section 8) and the lumped-mass test (section 4).

Drop test: positions positive downward, ``z1`` the sprung mass ``M``, ``z2``
the unsprung mass ``m``; stroke ``s = z1 − z2``, tire deflection ``δ = z2``::

    M·z̈1 = M·g − L − F_strut(s, ṡ, A_o, T, F_x)
    m·z̈2 = m·g + F_strut − F_tire(δ, δ̇)

and in service (MODEL.md 8.2, 8.5) the gas temperature, the wheel's spin-up
and the axle's fore-aft bending (``x`` aft positive, ``u = V_x − ẋ``)::

    dT/dt = (γ − 1)·T·A_a·ṡ/V + (T_a − T)/τ_th
    I_w·ω̇ = F_x·R,    F_x = μ_max·tanh(σ/σ_0)·F_tire,    σ = (u − ω·R)/max(u, 0.1 m/s)
    m·ẍ  = F_x − k_x·x − c_x·ẋ

State (last axis, :data:`DROP_STATE`): ``z1, v1, z2, v2`` (m, m/s), the valve's
orifice area (m², a first-order lag behind the commanded area, rate-limited in
service), the energy absorbed so far (J: orifice, seal and bearing friction, end
stops, tire damper, and in service the heat given to the wall, the tire's slip
and the fore-aft damper), then, appended so that the first six keep their
indices, ``gas_temperature`` (K; stays at ``T_a`` for the polytropic gas),
``wheel_speed`` ``ω`` (rad/s), ``fore_aft_deflection`` ``x`` (m),
``fore_aft_rate`` ``ẋ`` (m/s) and ``drag_work`` ``∫F_x·V_x dt`` (J), the work the
airframe's held forward speed does against the drag.  The energies are
integrated alongside so that the energy balance can be checked at every step.
Input (:data:`DROP_INPUT`): the commanded orifice area (m²).

At the defaults of every section-8 field (no forward speed, polytropic gas, no
rebound orifice, no rate limit, 15 °C, no oil deficit) the new states stay at
their start (``T_a`` and zeros), the new terms are exactly ``0.0`` or select the
v0 value, and every v0 state evolves bit for bit as before.

Lumped mass ("test two"): one mass on the strut, base fixed, gravity and lift
on the mass: ``M·s̈ = M·g − L − F_strut``.  State :data:`LUMPED_STATE`.
"""

import math

import numpy as np

from gear_env import units
from gear_env._jit import inline_kernel, kernel
from gear_env.params.drop import DropTestConfig
from gear_env.physics import strut as st
from gear_env.physics import tire as tr
from gear_env.physics._select import lazy_select, select, zero

_TIRE0 = len(st.STRUT_LAYOUT)
_DROP0 = _TIRE0 + len(tr.TIRE_LAYOUT)
DROP_LAYOUT = (
    st.STRUT_LAYOUT
    + tr.TIRE_LAYOUT
    + (
        "sprung_mass",
        "unsprung_mass",
        "lift_force",
        "gravity",
        # In service (MODEL.md 8.5): drop.horizontal_speed; k_x = m·(2π·f_x)², c_x = 2·ζ_x·√(k_x·m).
        "horizontal_speed",
        "fore_aft_stiffness",
        "fore_aft_damping",
    )
)
TIRE_STIFFNESS = _TIRE0 + tr.TIRE_STIFFNESS
TIRE_DAMPING = _TIRE0 + tr.TIRE_DAMPING
ROLLING_RADIUS = _TIRE0 + tr.ROLLING_RADIUS
WHEEL_INERTIA = _TIRE0 + tr.WHEEL_INERTIA
PEAK_FRICTION = _TIRE0 + tr.PEAK_FRICTION
SLIP_SCALE = _TIRE0 + tr.SLIP_SCALE
(
    SPRUNG_MASS,
    UNSPRUNG_MASS,
    LIFT_FORCE,
    GRAVITY,
    HORIZONTAL_SPEED,
    FORE_AFT_STIFFNESS,
    FORE_AFT_DAMPING,
) = range(_DROP0, len(DROP_LAYOUT))

DROP_STATE = (
    "z1",
    "v1",
    "z2",
    "v2",
    "orifice_area",
    "absorbed_energy",
    # In service (MODEL.md section 8), appended: the v0 columns keep their indices.
    "gas_temperature",
    "wheel_speed",
    "fore_aft_deflection",
    "fore_aft_rate",
    "drag_work",
)
Z1, V1, Z2, V2, AREA, ABSORBED, GAS_TEMPERATURE, WHEEL_SPEED, FORE_AFT, FORE_AFT_RATE, DRAG_WORK = range(
    len(DROP_STATE)
)
DROP_INPUT = ("orifice_area_command",)

LUMPED_LAYOUT = st.STRUT_LAYOUT + ("mass", "lift_force", "gravity")
LUMPED_MASS, LUMPED_LIFT_FORCE, LUMPED_GRAVITY = range(len(st.STRUT_LAYOUT), len(st.STRUT_LAYOUT) + 3)
LUMPED_STATE = ("stroke", "stroke_rate", "absorbed_energy", "gas_temperature")
STROKE, STROKE_RATE, LUMPED_ABSORBED, LUMPED_GAS_TEMPERATURE = range(len(LUMPED_STATE))


def pack_drop(config: DropTestConfig) -> np.ndarray:
    """The drop test's parameters as a float64 vector in :data:`DROP_LAYOUT` order.

    The strut is packed at the drop's ambient temperature (``P_0``, ``V_g``: see :data:`STRUT_LAYOUT`).
    """
    drop, strut = config.drop, config.strut
    lift = drop.lift_ratio * drop.weight
    fore_aft_stiffness = drop.unsprung_mass * (2.0 * math.pi * strut.fore_aft_frequency) ** 2
    fore_aft_damping = 2.0 * strut.fore_aft_damping_ratio * math.sqrt(fore_aft_stiffness * drop.unsprung_mass)
    tail = np.array(
        [
            drop.sprung_mass,
            drop.unsprung_mass,
            lift,
            units.STANDARD_GRAVITY,
            drop.horizontal_speed,
            fore_aft_stiffness,
            fore_aft_damping,
        ]
    )
    return np.concatenate([st.pack_strut(strut, drop.ambient_temperature), tr.pack_tire(config.tire), tail])


def pack_lumped(strut, mass: float, lift_ratio: float = 0.0) -> np.ndarray:
    """Parameters of the lumped-mass test in :data:`LUMPED_LAYOUT` order (the gas at its service temperature)."""
    lift = lift_ratio * mass * units.STANDARD_GRAVITY
    return np.concatenate([st.pack_strut(strut), np.array([mass, lift, units.STANDARD_GRAVITY])])


@inline_kernel
def valve_area(state, params, command):
    """The orifice area acting now: the lagged valve state, or the command for an ideal valve."""
    lagged = params[..., st.VALVE_TIME_CONSTANT] > 0.0
    return lagged * state[..., AREA] + (1.0 - lagged) * command[..., 0]


@inline_kernel
def drop_loads(state, params, command):
    """``(stroke, stroke_rate, F_gas, F_hyd, F_fric, F_stop, F_tire, F_x, u)`` of a drop-test state.

    :func:`drop_forces` and the drag ``F_x`` (N, aft on the wheel) with the axle's ground speed
    ``u = V_x − ẋ`` (m/s); ``F_fric`` includes the bearings' friction.
    """
    stroke = state[..., Z1] - state[..., Z2]
    stroke_rate = state[..., V1] - state[..., V2]
    area = valve_area(state, params, command)
    tire = tr.tire_force(state[..., Z2], state[..., V2], params[..., TIRE_STIFFNESS], params[..., TIRE_DAMPING])
    ground_speed = params[..., HORIZONTAL_SPEED] - state[..., FORE_AFT_RATE]
    drag = tr.moving_drag_force(
        params[..., HORIZONTAL_SPEED],
        ground_speed,
        state[..., WHEEL_SPEED],
        tire,
        params[..., ROLLING_RADIUS],
        params[..., PEAK_FRICTION],
        params[..., SLIP_SCALE],
    )
    gas, hydraulic, friction, stop = st.strut_forces(
        stroke, stroke_rate, area, params, state[..., GAS_TEMPERATURE], drag
    )
    return stroke, stroke_rate, gas, hydraulic, friction, stop, tire, drag, ground_speed


@kernel
def drop_forces(state, params, command):
    """``(stroke, stroke_rate, F_gas, F_hyd, F_fric, F_stop, F_tire)`` of a drop-test state."""
    stroke, stroke_rate, gas, hydraulic, friction, stop, tire, drag, ground_speed = drop_loads(state, params, command)
    return stroke, stroke_rate, gas, hydraulic, friction, stop, tire


@inline_kernel
def sprung_acceleration(strut_force, params):
    """``z̈1 = g − (L + F_strut)/M`` (m/s², downward): the sprung mass's equation of motion."""
    return params[..., GRAVITY] - (params[..., LIFT_FORCE] + strut_force) / params[..., SPRUNG_MASS]


@inline_kernel
def drop_derivatives(state, params, command, out):
    """Write ``d(state)/dt`` of the drop test into ``out`` (same shape as ``state``)."""
    stroke, stroke_rate, gas, hydraulic, friction, stop, tire, drag, ground_speed = drop_loads(state, params, command)
    strut = gas + hydraulic + friction + stop
    g = params[..., GRAVITY]
    wheel = params[..., UNSPRUNG_MASS]
    out[..., Z1] = state[..., V1]
    out[..., V1] = sprung_acceleration(strut, params)
    out[..., Z2] = state[..., V2]
    out[..., V2] = g + (strut - tire) / wheel
    tau = params[..., st.VALVE_TIME_CONSTANT]
    lag = (tau > 0.0) * (command[..., 0] - state[..., AREA]) / np.maximum(tau, 1e-12)
    limit = params[..., st.VALVE_RATE_LIMIT]
    out[..., AREA] = select(limit > 0.0, np.minimum(np.maximum(lag, -limit), limit), lag)
    tire_spring = params[..., TIRE_STIFFNESS] * np.maximum(state[..., Z2], 0.0)
    radius = params[..., ROLLING_RADIUS]
    wheel_speed = state[..., WHEEL_SPEED]
    fore_aft_rate = state[..., FORE_AFT_RATE]
    damper = params[..., FORE_AFT_DAMPING] * fore_aft_rate
    # Heat to the wall, the tire's slip and the fore-aft damper: exactly 0.0 at the v0 defaults.
    in_service_losses = (
        st._heat_rate_of_model(params[..., st.THERMAL_TIME_CONSTANT], state[..., GAS_TEMPERATURE], params)
        + drag * (ground_speed - wheel_speed * radius)
        + damper * fore_aft_rate
    )
    out[..., ABSORBED] = (
        (hydraulic + friction + stop) * stroke_rate + (tire - tire_spring) * state[..., V2]
    ) + in_service_losses
    out[..., GAS_TEMPERATURE] = st._temperature_rate_of_model(
        params[..., st.THERMAL_TIME_CONSTANT], stroke, stroke_rate, state[..., GAS_TEMPERATURE], params
    )
    out[..., WHEEL_SPEED] = drag * radius / params[..., WHEEL_INERTIA]
    out[..., FORE_AFT] = fore_aft_rate
    out[..., FORE_AFT_RATE] = (drag - params[..., FORE_AFT_STIFFNESS] * state[..., FORE_AFT] - damper) / wheel
    out[..., DRAG_WORK] = drag * params[..., HORIZONTAL_SPEED]


#: Weight of the spin-up's slip and bearing-friction modes in :func:`drop_stiffness_rate`.  Both are
#: first-order relaxations (real eigenvalues), where RK4 is stable up to ``|λ·h| = 2.785`` and at
#: ``|λ·h| = 2`` still decays them monotonically (amplification 1/3): they get twice the integrator's
#: ``|λ·h| = 1`` budget (``STABLE_RATE_STEP``) of the oscillatory modes.  The accuracy is the Radau test's.
RELAXATION_WEIGHT = 0.5


@inline_kernel
def spin_up_stiffness_rate(stroke, deflection, deflection_rate, fore_aft_rate, params):
    """Bound (1/s) on the spin-up's fast modes with a forward speed, see :func:`drop_stiffness_rate`.

    The fore-aft mode ``c_x/m + √(k_x/m)``, plus :data:`RELAXATION_WEIGHT` times the two first-order
    relaxations: the tire's slip on the wheel and the axle ``μ_max·F_tire·(R²/I_w + 1/m)/(σ_0·max(u, 0.1))``
    and the bearings' viscous friction at its largest load ``μ_b·(|N_u| + |N_l|)/(v_c·m_r)`` (dual model).
    """
    mass = params[..., SPRUNG_MASS]
    wheel = params[..., UNSPRUNG_MASS]
    reduced = mass * wheel / (mass + wheel)
    ground = tr.tire_force(deflection, deflection_rate, params[..., TIRE_STIFFNESS], params[..., TIRE_DAMPING])
    largest_drag = params[..., PEAK_FRICTION] * ground
    radius = params[..., ROLLING_RADIUS]
    speed = np.maximum(params[..., HORIZONTAL_SPEED] - fore_aft_rate, tr.SLIP_SPEED_FLOOR)
    slip = (
        largest_drag * (radius * radius / params[..., WHEEL_INERTIA] + 1.0 / wheel) / (params[..., SLIP_SCALE] * speed)
    )
    fore_aft = params[..., FORE_AFT_DAMPING] / wheel + np.sqrt(params[..., FORE_AFT_STIFFNESS] / wheel)
    upper, lower = st.bearing_loads(stroke, largest_drag, params)
    bearing = (
        params[..., st.FRICTION_DUAL]
        * params[..., st.BEARING_FRICTION]
        * (np.abs(upper) + np.abs(lower))
        / (params[..., st.FRICTION_CUTOFF_SPEED] * reduced)
    )
    return fore_aft + RELAXATION_WEIGHT * (slip + bearing)


_spin_up_rate_if_moving = lazy_select(spin_up_stiffness_rate, zero)


@inline_kernel
def drop_stiffness_rate(state, params, command):
    """Bound (1/s) on the fastest eigenvalue of the drop test, for the integrator's sub-steps.

    The orifice damping dominates at small orifices and high stroke rates; an
    engaged end stop adds ``c_stop/m + √(k_stop/m)`` on the reduced mass.  In
    service: the thermal gas's temperature mode (:func:`~gear_env.physics.strut.gas_stiffness_rate`)
    and, with a forward speed, the tire's slip on the wheel and the axle,
    ``μ_max·F_tire·(R²/I_w + 1/m)/(σ_0·max(u, 0.1))`` (about 3,000 1/s at the peak
    of an in-service drop; the slope of ``tanh`` bounded by 1), the fore-aft mode
    ``c_x/m + √(k_x/m)``, and the bearings' viscous friction at its largest load
    ``μ_b·(|N_u| + |N_l|)/(v_c·m_r)`` (dual model); the slip and the bearings, real
    relaxations, count at :data:`RELAXATION_WEIGHT`.  Each is exactly 0.0 at the v0 defaults.
    """
    mass = params[..., SPRUNG_MASS]
    wheel = params[..., UNSPRUNG_MASS]
    reduced = mass * wheel / (mass + wheel)
    stroke = state[..., Z1] - state[..., Z2]
    stroke_rate = state[..., V1] - state[..., V2]
    # The valve moves toward the command within a step: the smaller area bounds the damping.
    area = st.flow_area(stroke_rate, np.minimum(valve_area(state, params, command), command[..., 0]), params)
    orifice = st.orifice_stiffness_rate(stroke_rate, area, params, reduced)
    in_stop = (stroke < 0.0) + (stroke > params[..., st.MAX_STROKE])
    stop = in_stop * (params[..., st.STOP_DAMPING] / reduced + np.sqrt(params[..., st.STOP_STIFFNESS] / reduced))
    tire = params[..., TIRE_DAMPING] / wheel + np.sqrt(params[..., TIRE_STIFFNESS] / wheel)
    # In service.
    spin_up = _spin_up_rate_if_moving(
        params[..., HORIZONTAL_SPEED], stroke, state[..., Z2], state[..., V2], state[..., FORE_AFT_RATE], params
    )
    gas = st._stiffness_rate_of_model(params[..., st.THERMAL_TIME_CONSTANT], stroke, stroke_rate, params)
    return orifice + stop + tire + (spin_up + gas)


@kernel
def lumped_derivatives(state, params, command, out):
    """Write ``d(state)/dt`` of the lumped-mass test; ``command`` is the orifice area."""
    stroke_rate = state[..., STROKE_RATE]
    temperature = state[..., LUMPED_GAS_TEMPERATURE]
    gas, hydraulic, friction, stop = st.strut_forces(
        state[..., STROKE], stroke_rate, command[..., 0], params, temperature, 0.0
    )
    mass = params[..., LUMPED_MASS]
    out[..., STROKE] = stroke_rate
    out[..., STROKE_RATE] = (
        params[..., LUMPED_GRAVITY] - (params[..., LUMPED_LIFT_FORCE] + gas + hydraulic + friction + stop) / mass
    )
    out[..., LUMPED_ABSORBED] = (hydraulic + friction + stop) * stroke_rate + st.gas_heat_rate(temperature, params)
    out[..., LUMPED_GAS_TEMPERATURE] = st.gas_temperature_rate(state[..., STROKE], stroke_rate, temperature, params)


@kernel
def lumped_stiffness_rate(state, params, command):
    """Fastest decay rate (1/s) of the orifice damping on the lumped mass (and of the thermal gas), and of the end
    stops, ``c_stop/m + √(k_stop/m)``, whether engaged or not: a light mass that the preload drives into the
    extension stop gets there within a step it began off the stop, and diverged (about 1e5 1/s at 1 kg, against
    170 at the paper's 4,536 kg, far below its accuracy bound)."""
    stroke = state[..., STROKE]
    stroke_rate = state[..., STROKE_RATE]
    mass = params[..., LUMPED_MASS]
    area = st.flow_area(stroke_rate, command[..., 0], params)
    stop = params[..., st.STOP_DAMPING] / mass + np.sqrt(params[..., st.STOP_STIFFNESS] / mass)
    orifice = st.orifice_stiffness_rate(stroke_rate, area, params, mass)
    return orifice + st.gas_stiffness_rate(stroke, stroke_rate, params) + stop


def lumped_initial_state(strut, sink_rate: float) -> np.ndarray:
    """Start of the lumped-mass test: full extension, moving at ``sink_rate``, the gas at its service temperature."""
    return np.array([0.0, sink_rate, 0.0, strut.service_temperature])


def preload_equilibrium_stroke(config: DropTestConfig) -> float:
    """Stroke (m, slightly negative) where the extension stop holds the preload in free fall.

    Falling freely with lift ``L``, both masses accelerate alike only if the
    strut carries ``−m·L/(M + m)`` (tension); with no lift, zero.  The gas
    preload is then balanced by the extension stop, ``F_gas(s) + k_stop·s = −m·L/(M+m)``,
    solved by fixed-point iteration (``F_gas`` barely changes over the fraction of a
    millimetre involved).  The gas is at the ambient temperature, where the thermal gas follows
    the isothermal law.
    """
    strut, drop = config.strut, config.drop
    lift = drop.lift_ratio * drop.weight
    target = -drop.unsprung_mass * lift / drop.total_mass
    pressure, volume = strut.charged_pressure(drop.ambient_temperature), strut.gas_volume
    exponent = strut.polytropic_exponent if strut.thermal_time_constant is None else 1.0
    stroke = 0.0
    for _ in range(4):
        gas = st.gas_force(stroke, strut.piston_area, pressure, volume, exponent)
        stroke = (target - gas) / strut.stop_stiffness
    return stroke


def drop_initial_state(config: DropTestConfig, orifice_area: float) -> np.ndarray:
    """Start of a drop: tire ``drop_height`` above the ground, both masses at the sink rate.

    The gas at the ambient temperature, the wheel not turning, the axle undeflected, no work done yet.
    """
    drop = config.drop
    stroke = preload_equilibrium_stroke(config)
    z2 = -drop.drop_height
    state = np.zeros(len(DROP_STATE))
    state[[Z1, V1, Z2, V2, AREA]] = (z2 + stroke, drop.sink_rate, z2, drop.sink_rate, orifice_area)
    state[GAS_TEMPERATURE] = drop.ambient_temperature
    return state


def drop_energy_residual(state, params):
    """Energy balance of drop-test states (J): zero for exact integration.

    ``kinetic + gas + tire spring + absorbed − work of gravity and lift`` minus its
    initial value; ``state`` has time (and batch) leading axes, the first entry
    along axis 0 is the start.  In service also the wheel's spin ``½·I_w·ω²``, the
    axle's fore-aft motion ``½·m·ẋ² + ½·k_x·x²`` and minus the drag's work
    ``∫F_x·V_x dt``; the gas energy is the polytropic closed form, or for the thermal
    gas its internal energy ``C·(T − T_a)`` (the heat to the wall is in ``absorbed``).
    """
    state = np.asarray(state)
    stroke = state[..., Z1] - state[..., Z2]
    kinetic = (
        0.5 * params[..., SPRUNG_MASS] * state[..., V1] ** 2 + 0.5 * params[..., UNSPRUNG_MASS] * state[..., V2] ** 2
    )
    polytropic = st.gas_energy(
        stroke,
        params[..., st.PISTON_AREA],
        params[..., st.EXTENDED_PRESSURE],
        params[..., st.EXTENDED_VOLUME],
        params[..., st.POLYTROPIC_EXPONENT],
    )
    thermal = st.thermal_gas_energy(
        state[..., GAS_TEMPERATURE],
        params[..., st.PISTON_AREA],
        params[..., st.EXTENDED_PRESSURE],
        params[..., st.EXTENDED_VOLUME],
        params[..., st.HEAT_CAPACITY_RATIO],
        params[..., st.AMBIENT_TEMPERATURE],
    )
    gas = np.where(params[..., st.THERMAL_TIME_CONSTANT] > 0.0, thermal, polytropic)
    tire = 0.5 * params[..., TIRE_STIFFNESS] * np.maximum(state[..., Z2], 0.0) ** 2
    g = params[..., GRAVITY]
    potential = (
        -(params[..., SPRUNG_MASS] * g - params[..., LIFT_FORCE]) * state[..., Z1]
        - params[..., UNSPRUNG_MASS] * g * state[..., Z2]
    )
    total = kinetic + gas + tire + state[..., ABSORBED] + potential
    # In service: exactly 0.0 at the v0 defaults (ω, x, ẋ and the drag's work stay 0).
    spin_and_bending = (
        0.5 * params[..., WHEEL_INERTIA] * state[..., WHEEL_SPEED] ** 2
        + 0.5 * params[..., UNSPRUNG_MASS] * state[..., FORE_AFT_RATE] ** 2
        + 0.5 * params[..., FORE_AFT_STIFFNESS] * state[..., FORE_AFT] ** 2
        - state[..., DRAG_WORK]
    )
    total = total + spin_and_bending
    return total - total[0]
