"""The servo-hydraulic actuator (MODEL.md section 5).

Spool signal ``x ∈ [−1, 1]`` (clamped here), displacement ``y`` (m) from the
initial length, load pressure ``P_L`` (Pa)::

    simple:        ẏ = (c_x/c_y)·x
    compressible:  q = c_x·x − c_p·P_L
    turbulent:     q = C_d·A_port·x·√((P_s − sign(x)·P_L)/ρ)
    both:          (V/K_B)·Ṗ_L = q − L_leak·P_L − c_y·ẏ,  M_a·ÿ = c_y·P_L − B·ẏ − K·y − F_load

and a relief valve keeps ``|P_L| ≤ P_s``.  Parameters are packed in
:data:`ACTUATOR_LAYOUT` order; the retraction model (:mod:`gear_env.physics.retraction`)
starts its own layout with the same entries, so every kernel here works on
both.  State of the stand-alone test (:data:`ACTUATOR_STATE`): ``y, ẏ, P_L``;
the simple model uses only ``y`` (its ``ẏ`` is algebraic, ``(c_x/c_y)·x``, and
the state's ``ẏ`` and ``P_L`` stay at their initial values).  Input
(:data:`ACTUATOR_INPUT`): ``x``.

All kernels are element-wise: scalars or arrays with a leading batch axis.
The equations are kernels on scalars (:func:`valve_flow_of`,
:func:`continuity_rates`, :func:`piston_force_of`, :func:`simple_velocity_of`)
that :func:`actuator_derivatives` and the retraction's derivatives call with
the parameters read once; the kernels taking ``params`` wrap the same ones.
"""

import numpy as np

from gear_env._jit import inline_kernel, kernel
from gear_env.params.actuator import ActuatorParams

ACTUATOR_LAYOUT = (
    "flow_gain",
    "flow_pressure_coefficient",
    "leakage_coefficient",
    "piston_area",
    "chamber_volume",
    "bulk_modulus",
    "mass",
    "damping",
    "load_stiffness",
    "load_force",
    "supply_pressure",
    "relief_band",
    "model_simple",  # 1.0 for the "simple" model, else 0.0
    "model_turbulent",  # 1.0 for the "turbulent" valve law, else 0.0
    "discharge_coefficient",
    "port_area",
    "oil_density",
    "transition_pressure",
)
(
    FLOW_GAIN,
    FLOW_PRESSURE_COEFFICIENT,
    LEAKAGE_COEFFICIENT,
    PISTON_AREA,
    CHAMBER_VOLUME,
    BULK_MODULUS,
    MASS,
    DAMPING,
    LOAD_STIFFNESS,
    LOAD_FORCE,
    SUPPLY_PRESSURE,
    RELIEF_BAND,
    MODEL_SIMPLE,
    MODEL_TURBULENT,
    DISCHARGE_COEFFICIENT,
    PORT_AREA,
    OIL_DENSITY,
    TRANSITION_PRESSURE,
) = range(len(ACTUATOR_LAYOUT))

ACTUATOR_STATE = ("displacement", "velocity", "load_pressure")
Y, YDOT, PRESSURE = range(len(ACTUATOR_STATE))
ACTUATOR_INPUT = ("servo_input",)


def pack_actuator(actuator: ActuatorParams) -> np.ndarray:
    """The actuator's fields as a float64 vector in :data:`ACTUATOR_LAYOUT` order."""
    values = {name: getattr(actuator, name) for name in ACTUATOR_LAYOUT if not name.startswith("model_")}
    values["model_simple"] = 1.0 if actuator.model == "simple" else 0.0
    values["model_turbulent"] = 1.0 if actuator.model == "turbulent" else 0.0
    return np.array([values[name] for name in ACTUATOR_LAYOUT], dtype=np.float64)


@inline_kernel
def clamp_input(x):
    """The spool cannot open beyond its ports: ``x`` limited to ``[−1, 1]``."""
    return np.minimum(1.0, np.maximum(-1.0, x))


@inline_kernel
def linear_valve_flow(x, load_pressure, flow_gain, flow_pressure_coefficient):
    """Linearized valve flow ``q = c_x·x − c_p·P_L`` (m³/s)."""
    return flow_gain * x - flow_pressure_coefficient * load_pressure


@inline_kernel
def turbulent_valve_flow(
    x, load_pressure, discharge_coefficient, port_area, supply_pressure, oil_density, transition_pressure
):
    """Orifice flow ``C_d·A_port·x·√((P_s − sign(x)·P_L)/ρ)`` (m³/s).

    Below ``transition_pressure`` the flow is linear in the pressure drop (the
    laminar end of a real orifice), which keeps ``∂q/∂P_L`` finite where the
    load pressure approaches the supply; it is continuous at the transition.
    """
    drop = np.maximum(supply_pressure - np.sign(x) * load_pressure, 0.0)
    return discharge_coefficient * port_area * x * drop / np.sqrt(oil_density * np.maximum(drop, transition_pressure))


@inline_kernel
def valve_flow_of(
    x, load_pressure, turbulent, flow_gain, flow_pressure_coefficient, discharge_coefficient, port_area,
    supply_pressure, oil_density, transition_pressure,
):  # fmt: skip
    """Flow into the actuator (m³/s): the orifice law where ``turbulent`` is 1, else the linear one; ``x`` clamped.

    The valve law on scalars, so that the integrator's rows pass no array (a kernel taking the parameter
    vector pays its reference count on every call).
    """
    linear = linear_valve_flow(x, load_pressure, flow_gain, flow_pressure_coefficient)
    orifice = turbulent_valve_flow(
        x, load_pressure, discharge_coefficient, port_area, supply_pressure, oil_density, transition_pressure
    )
    return turbulent * orifice + (1.0 - turbulent) * linear


@inline_kernel
def valve_flow(x, load_pressure, params):
    """Flow into the actuator of the packed parameters' valve law (m³/s); ``x`` already clamped."""
    return valve_flow_of(
        x,
        load_pressure,
        params[..., MODEL_TURBULENT],
        params[..., FLOW_GAIN],
        params[..., FLOW_PRESSURE_COEFFICIENT],
        params[..., DISCHARGE_COEFFICIENT],
        params[..., PORT_AREA],
        params[..., SUPPLY_PRESSURE],
        params[..., OIL_DENSITY],
        params[..., TRANSITION_PRESSURE],
    )


@inline_kernel
def valve_flow_slope(x, load_pressure, params):
    """A bound of ``|∂q/∂P_L|`` of the valve law (m³/(s·Pa)), for the stiffness estimate: ``c_p`` in the linear
    law, and in the turbulent law its secant slope ``|q|/ΔP``, twice the tangent's ``|q|/(2·ΔP)``."""
    turbulent = params[..., MODEL_TURBULENT]
    drop = np.maximum(params[..., SUPPLY_PRESSURE] - np.sign(x) * load_pressure, params[..., TRANSITION_PRESSURE])
    orifice = (
        params[..., DISCHARGE_COEFFICIENT]
        * params[..., PORT_AREA]
        * np.abs(x)
        / np.sqrt(params[..., OIL_DENSITY] * drop)
    )
    return turbulent * orifice + (1.0 - turbulent) * params[..., FLOW_PRESSURE_COEFFICIENT]


@inline_kernel
def relief_factor(load_pressure, raw_rate, supply_pressure, relief_band):
    """Fraction (0 to 1) of the pressure rate the relief valve lets through.

    1 below ``P_s − relief_band``, falling linearly to 0 at ``P_s`` when the
    rate pushes ``|P_L|`` outward; the rest of the flow leaves through the
    relief valve.  Exact integration can then never pass ``P_s``.
    """
    upward = np.minimum(1.0, np.maximum(0.0, (supply_pressure - load_pressure) / relief_band))
    downward = np.minimum(1.0, np.maximum(0.0, (supply_pressure + load_pressure) / relief_band))
    return (raw_rate > 0.0) * upward + (raw_rate <= 0.0) * downward


@inline_kernel
def continuity_rates(
    flow, load_pressure, piston_velocity, volume, leakage_coefficient, piston_area, bulk_modulus, supply_pressure,
    relief_band,
):  # fmt: skip
    """``(Ṗ_L, q_relief)`` (Pa/s, m³/s) of the continuity equation with the valve's flow ``q`` given, on scalars."""
    net = flow - leakage_coefficient * load_pressure - piston_area * piston_velocity
    compliance = volume / bulk_modulus
    factor = relief_factor(load_pressure, net, supply_pressure, relief_band)
    return factor * net / compliance, (1.0 - factor) * net


@inline_kernel
def pressure_flows_in(x, load_pressure, piston_velocity, params, volume):
    """``(Ṗ_L, q, q_relief)``: the load-pressure rate (Pa/s), valve flow and relief flow (m³/s), ``x`` already
    clamped, from continuity ``(V/K_B)·Ṗ_L = q − L_leak·P_L − c_y·ẏ − q_relief`` with the compressed volume
    ``V`` (m³) given.

    The retraction's chambers follow the stroke (``volume`` then the two chambers in series,
    :func:`gear_env.physics.retraction.effective_volume`); the stand-alone actuator passes its fixed volume.
    """
    q = valve_flow(x, load_pressure, params)
    rate, relief = continuity_rates(
        q,
        load_pressure,
        piston_velocity,
        volume,
        params[..., LEAKAGE_COEFFICIENT],
        params[..., PISTON_AREA],
        params[..., BULK_MODULUS],
        params[..., SUPPLY_PRESSURE],
        params[..., RELIEF_BAND],
    )
    return rate, q, relief


@inline_kernel
def piston_force_of(displacement, velocity, load_pressure, piston_area, damping, load_stiffness, load_force):
    """Net force on the piston apart from its inertia, ``c_y·P_L − B·ẏ − K·y − F_load`` (N), on scalars."""
    return piston_area * load_pressure - damping * velocity - load_stiffness * displacement - load_force


@inline_kernel
def simple_velocity_of(x, flow_gain, piston_area):
    """The simple model's ``ẏ = (c_x/c_y)·x`` (m/s) on scalars; ``x`` already clamped."""
    return flow_gain / piston_area * x


@kernel
def simple_velocity(x, params):
    """:func:`simple_velocity_of` with the packed parameters' flow gain and piston area (m/s)."""
    return simple_velocity_of(x, params[..., FLOW_GAIN], params[..., PISTON_AREA])


@kernel
def actuator_derivatives(state, params, command, out):
    """Write ``d(state)/dt`` of the stand-alone actuator into ``out``.

    The parameters are read once and the equations called on scalars (no array passed below this level).
    """
    x = clamp_input(command[..., 0])
    simple = params[..., MODEL_SIMPLE]
    y = state[..., Y]
    v = state[..., YDOT]
    p = state[..., PRESSURE]
    area = params[..., PISTON_AREA]
    flow_gain = params[..., FLOW_GAIN]
    q = valve_flow_of(
        x,
        p,
        params[..., MODEL_TURBULENT],
        flow_gain,
        params[..., FLOW_PRESSURE_COEFFICIENT],
        params[..., DISCHARGE_COEFFICIENT],
        params[..., PORT_AREA],
        params[..., SUPPLY_PRESSURE],
        params[..., OIL_DENSITY],
        params[..., TRANSITION_PRESSURE],
    )
    rate, relief = continuity_rates(
        q,
        p,
        v,
        params[..., CHAMBER_VOLUME],
        params[..., LEAKAGE_COEFFICIENT],
        area,
        params[..., BULK_MODULUS],
        params[..., SUPPLY_PRESSURE],
        params[..., RELIEF_BAND],
    )
    force = piston_force_of(y, v, p, area, params[..., DAMPING], params[..., LOAD_STIFFNESS], params[..., LOAD_FORCE])
    out[..., Y] = simple * simple_velocity_of(x, flow_gain, area) + (1.0 - simple) * v
    out[..., YDOT] = (1.0 - simple) * force / params[..., MASS]
    out[..., PRESSURE] = (1.0 - simple) * rate


# The stiffness bounds (the Actuator's and the Retraction's) call this chain once per member and step with
# the parameter row; inlined, the Actuator's serial step at N = 256 took 475-480 ns a member where it took
# 594-628 as calls (the same arithmetic, bit for bit).
@inline_kernel
def hydraulic_rates(x, load_pressure, piston_velocity, params):
    """Decay rates (1/s) of the pressure alone: valve slope and leakage, and the relief valve's cut-off."""
    return hydraulic_rates_in(x, load_pressure, piston_velocity, params, params[..., CHAMBER_VOLUME])


@inline_kernel
def hydraulic_rates_in(x, load_pressure, piston_velocity, params, volume):
    """:func:`hydraulic_rates` with the compressed volume ``V`` (m³) given (see :func:`pressure_flows_in`)."""
    raw_rate, q, relief = pressure_flows_in(x, load_pressure, piston_velocity, params, volume)
    net = raw_rate + relief * params[..., BULK_MODULUS] / volume
    stiffness = params[..., BULK_MODULUS] / volume
    leak = stiffness * (valve_flow_slope(x, load_pressure, params) + params[..., LEAKAGE_COEFFICIENT])
    # Over the relief band the rate is scaled by (P_s − |P_L|)/band: slope |Ṗ|/band.
    return leak + np.abs(net) / params[..., RELIEF_BAND]


@kernel
def actuator_stiffness_rate(state, params, command):
    """Fastest rate (1/s) of the actuator, for the integrator's sub-steps.

    The piston on the oil column and load spring oscillates at
    ``√((K_B·c_y²/V + K)/M_a)``; add the pressure decay rates and ``B/M_a``.
    The sum bounds the largest eigenvalue magnitude.  Zero for the simple model.
    """
    x = clamp_input(command[..., 0])
    mass = params[..., MASS]
    stiffness = params[..., BULK_MODULUS] * params[..., PISTON_AREA] ** 2 / params[..., CHAMBER_VOLUME]
    frequency = np.sqrt((stiffness + params[..., LOAD_STIFFNESS]) / mass)
    rates = frequency + params[..., DAMPING] / mass + hydraulic_rates(x, state[..., PRESSURE], state[..., YDOT], params)
    return (1.0 - params[..., MODEL_SIMPLE]) * rates
