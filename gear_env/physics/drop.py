"""The two-mass drop test (MODEL.md section 3) and the lumped-mass test (section 4).

Drop test: positions positive downward, ``z1`` the sprung mass ``M``, ``z2``
the unsprung mass ``m``; stroke ``s = z1 − z2``, tire deflection ``δ = z2``::

    M·z̈1 = M·g − L − F_strut(s, ṡ, A_o)
    m·z̈2 = m·g + F_strut − F_tire(δ, δ̇)

State (last axis, :data:`DROP_STATE`): ``z1, v1, z2, v2`` (m, m/s), the valve's
orifice area (m², a first-order lag behind the commanded area) and the energy
absorbed so far by the orifice, the seal friction, the end stops and the tire
damper (J), integrated alongside so that the energy balance can be checked at
every step.  Input (:data:`DROP_INPUT`): the commanded orifice area (m²).

Lumped mass ("test two"): one mass on the strut, base fixed, gravity and lift
on the mass: ``M·s̈ = M·g − L − F_strut``.  State :data:`LUMPED_STATE`.
"""

import numpy as np

from gear_env import units
from gear_env._jit import kernel
from gear_env.params.drop import DropTestConfig
from gear_env.physics import strut as st
from gear_env.physics import tire as tr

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
    )
)
TIRE_STIFFNESS = _TIRE0 + tr.TIRE_STIFFNESS
TIRE_DAMPING = _TIRE0 + tr.TIRE_DAMPING
SPRUNG_MASS, UNSPRUNG_MASS, LIFT_FORCE, GRAVITY = range(_DROP0, _DROP0 + 4)

DROP_STATE = ("z1", "v1", "z2", "v2", "orifice_area", "absorbed_energy")
Z1, V1, Z2, V2, AREA, ABSORBED = range(len(DROP_STATE))
DROP_INPUT = ("orifice_area_command",)

LUMPED_LAYOUT = st.STRUT_LAYOUT + ("mass", "lift_force", "gravity")
LUMPED_MASS, LUMPED_LIFT_FORCE, LUMPED_GRAVITY = range(len(st.STRUT_LAYOUT), len(st.STRUT_LAYOUT) + 3)
LUMPED_STATE = ("stroke", "stroke_rate", "absorbed_energy")
STROKE, STROKE_RATE, LUMPED_ABSORBED = range(len(LUMPED_STATE))


def pack_drop(config: DropTestConfig) -> np.ndarray:
    """The drop test's parameters as a float64 vector in :data:`DROP_LAYOUT` order."""
    drop = config.drop
    lift = drop.lift_ratio * drop.weight
    tail = np.array([drop.sprung_mass, drop.unsprung_mass, lift, units.STANDARD_GRAVITY])
    return np.concatenate([st.pack_strut(config.strut), tr.pack_tire(config.tire), tail])


def pack_lumped(strut, mass: float, lift_ratio: float = 0.0) -> np.ndarray:
    """Parameters of the lumped-mass test in :data:`LUMPED_LAYOUT` order."""
    lift = lift_ratio * mass * units.STANDARD_GRAVITY
    return np.concatenate([st.pack_strut(strut), np.array([mass, lift, units.STANDARD_GRAVITY])])


@kernel
def valve_area(state, params, command):
    """The orifice area acting now: the lagged valve state, or the command for an ideal valve."""
    lagged = params[..., st.VALVE_TIME_CONSTANT] > 0.0
    return lagged * state[..., AREA] + (1.0 - lagged) * command[..., 0]


@kernel
def drop_forces(state, params, command):
    """``(stroke, stroke_rate, F_gas, F_hyd, F_fric, F_stop, F_tire)`` of a drop-test state."""
    stroke = state[..., Z1] - state[..., Z2]
    stroke_rate = state[..., V1] - state[..., V2]
    area = valve_area(state, params, command)
    gas, hydraulic, friction, stop = st.strut_forces(stroke, stroke_rate, area, params)
    tire = tr.tire_force(state[..., Z2], state[..., V2], params[..., TIRE_STIFFNESS], params[..., TIRE_DAMPING])
    return stroke, stroke_rate, gas, hydraulic, friction, stop, tire


@kernel
def drop_derivatives(state, params, command, out):
    """Write ``d(state)/dt`` of the drop test into ``out`` (same shape as ``state``)."""
    stroke, stroke_rate, gas, hydraulic, friction, stop, tire = drop_forces(state, params, command)
    strut = gas + hydraulic + friction + stop
    g = params[..., GRAVITY]
    out[..., Z1] = state[..., V1]
    out[..., V1] = g - (params[..., LIFT_FORCE] + strut) / params[..., SPRUNG_MASS]
    out[..., Z2] = state[..., V2]
    out[..., V2] = g + (strut - tire) / params[..., UNSPRUNG_MASS]
    tau = params[..., st.VALVE_TIME_CONSTANT]
    out[..., AREA] = (tau > 0.0) * (command[..., 0] - state[..., AREA]) / np.maximum(tau, 1e-12)
    tire_spring = params[..., TIRE_STIFFNESS] * np.maximum(state[..., Z2], 0.0)
    out[..., ABSORBED] = (hydraulic + friction + stop) * stroke_rate + (tire - tire_spring) * state[..., V2]


@kernel
def drop_stiffness_rate(state, params, command):
    """Bound (1/s) on the fastest eigenvalue of the drop test, for the integrator's sub-steps.

    The orifice damping dominates at small orifices and high stroke rates; an
    engaged end stop adds ``c_stop/m + √(k_stop/m)`` on the reduced mass.
    """
    mass = params[..., SPRUNG_MASS]
    wheel = params[..., UNSPRUNG_MASS]
    reduced = mass * wheel / (mass + wheel)
    # The valve moves toward the command within a step: the smaller area bounds the damping.
    area = np.minimum(valve_area(state, params, command), command[..., 0])
    stroke = state[..., Z1] - state[..., Z2]
    stroke_rate = state[..., V1] - state[..., V2]
    orifice = st.orifice_stiffness_rate(stroke_rate, area, params, reduced)
    in_stop = (stroke < 0.0) + (stroke > params[..., st.MAX_STROKE])
    stop = in_stop * (params[..., st.STOP_DAMPING] / reduced + np.sqrt(params[..., st.STOP_STIFFNESS] / reduced))
    tire = params[..., TIRE_DAMPING] / wheel + np.sqrt(params[..., TIRE_STIFFNESS] / wheel)
    return orifice + stop + tire


@kernel
def lumped_derivatives(state, params, command, out):
    """Write ``d(state)/dt`` of the lumped-mass test; ``command`` is the orifice area."""
    stroke_rate = state[..., STROKE_RATE]
    gas, hydraulic, friction, stop = st.strut_forces(state[..., STROKE], stroke_rate, command[..., 0], params)
    mass = params[..., LUMPED_MASS]
    out[..., STROKE] = stroke_rate
    out[..., STROKE_RATE] = (
        params[..., LUMPED_GRAVITY] - (params[..., LUMPED_LIFT_FORCE] + gas + hydraulic + friction + stop) / mass
    )
    out[..., LUMPED_ABSORBED] = (hydraulic + friction + stop) * stroke_rate


@kernel
def lumped_stiffness_rate(state, params, command):
    """Fastest decay rate (1/s) of the orifice damping on the lumped mass."""
    return st.orifice_stiffness_rate(state[..., STROKE_RATE], command[..., 0], params, params[..., LUMPED_MASS])


def preload_equilibrium_stroke(config: DropTestConfig) -> float:
    """Stroke (m, slightly negative) where the extension stop holds the preload in free fall.

    Falling freely with lift ``L``, both masses accelerate alike only if the
    strut carries ``−m·L/(M + m)`` (tension); with no lift, zero.  The gas
    preload is then balanced by the extension stop, ``F_gas(s) + k_stop·s = −m·L/(M+m)``,
    solved by fixed-point iteration (``F_gas`` barely changes over the fraction of a
    millimetre involved).
    """
    strut, drop = config.strut, config.drop
    lift = drop.lift_ratio * drop.weight
    target = -drop.unsprung_mass * lift / drop.total_mass
    stroke = 0.0
    for _ in range(4):
        gas = st.gas_force(
            stroke, strut.piston_area, strut.extended_pressure, strut.extended_volume, strut.polytropic_exponent
        )
        stroke = (target - gas) / strut.stop_stiffness
    return stroke


def drop_initial_state(config: DropTestConfig, orifice_area: float) -> np.ndarray:
    """Start of a drop: tire ``drop_height`` above the ground, both masses at the sink rate."""
    drop = config.drop
    stroke = preload_equilibrium_stroke(config)
    z2 = -drop.drop_height
    state = np.zeros(len(DROP_STATE))
    state[[Z1, V1, Z2, V2, AREA]] = (z2 + stroke, drop.sink_rate, z2, drop.sink_rate, orifice_area)
    return state


def drop_energy_residual(state, params):
    """Energy balance of drop-test states (J): zero for exact integration.

    ``kinetic + gas + tire spring + absorbed − work of gravity and lift`` minus its
    initial value; ``state`` has time (and batch) leading axes, the first entry
    along axis 0 is the start.
    """
    state = np.asarray(state)
    stroke = state[..., Z1] - state[..., Z2]
    kinetic = (
        0.5 * params[..., SPRUNG_MASS] * state[..., V1] ** 2 + 0.5 * params[..., UNSPRUNG_MASS] * state[..., V2] ** 2
    )
    gas = st.gas_energy(
        stroke,
        params[..., st.PISTON_AREA],
        params[..., st.EXTENDED_PRESSURE],
        params[..., st.EXTENDED_VOLUME],
        params[..., st.POLYTROPIC_EXPONENT],
    )
    tire = 0.5 * params[..., TIRE_STIFFNESS] * np.maximum(state[..., Z2], 0.0) ** 2
    g = params[..., GRAVITY]
    potential = (
        -(params[..., SPRUNG_MASS] * g - params[..., LIFT_FORCE]) * state[..., Z1]
        - params[..., UNSPRUNG_MASS] * g * state[..., Z2]
    )
    total = kinetic + gas + tire + state[..., ABSORBED] + potential
    return total - total[0]
