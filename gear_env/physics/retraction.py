"""Retraction of the F-15-like nose gear driven by the servo-hydraulic actuator (MODEL.md section 6).

One degree of freedom: the leg angle ``θ`` (rad) about the trunnion, 0
down-locked, ``θ_up`` up-locked, swinging forward (body axes ``x`` forward,
``z`` up; see :mod:`gear_env.params.retraction`).  The actuator joins the
airframe point ``A`` to the leg point ``B(θ)`` (both relative to the trunnion);
its length is ``ℓ(θ) = |B(θ) − A|`` and its stroke ``y = ℓ(0) − ℓ(θ)``
(retraction shortens it).  With ``F`` the piston force along the actuator,
positive pulling (toward positive ``y``)::

    (I + M_a·ℓ'²)·θ̈ + M_a·ℓ'·ℓ''·θ̇² = −F·ℓ' + τ_gravity + τ_drag + τ_hinge + τ_stop
    F = c_y·P_L − B·ẏ − K·y − F_load,   ẏ = −ℓ'·θ̇
    (V/K_B)·Ṗ_L = q(x, P_L) − L_leak·P_L − c_y·ẏ   (with the relief valve)

(Lagrange's equation with the piston's kinetic energy ``½·M_a·ẏ²``; gravity on
the piston is neglected in v0.)  State (:data:`RETRACTION_STATE`): ``θ, θ̇, P_L``,
the energy absorbed so far (J): dissipated by leakage, valve, damping,
friction, stop damping and the relief valve, minus the work the valve supplies
and the air does, so that :func:`retraction_energy_residual` checks the energy
balance; and the up-lock latch's two states (zero in v0, see below).  Input:
the servo signal ``x ∈ [−1, 1]``, or with ``force_input`` (see
:func:`pack_retraction`) the piston force ``F`` itself (N, the constant-force
or prescribed-force actuator; the hydraulics are then frozen).

In service (MODEL.md section 9, ``Retraction-v1``), each switched by a config
field whose default keeps v0's arithmetic bit for bit (a branch,
:func:`~gear_env.physics._select.select`, never a multiplicative gate):

* **Latch** (``geometry.latch``): ``lock_time`` is 0 until the leg first
  reaches ``θ ≥ θ_up`` and from then on grows at 1/s (the time since the hook
  closed; RK4 integrates it, so the capture is resolved to a sub-step and the
  flag is part of the state, pickled and reset with it).  Latched, a bilateral
  spring-damper ``τ_lock = −k_lock·(θ − θ_up) − c_lock·θ̇`` replaces the
  one-sided up-lock stop.  ``peak_lock_torque`` holds the largest ``|τ_lock|``
  so far: while ``|τ_lock|`` is at its running peak and rising its rate is
  ``d|τ_lock|/dt`` (from the same step's ``θ̈``), and it closes any gap (the
  damper's jump at the capture) at :data:`PEAK_HOLD_RATE`.
* **Chamber volumes** (``geometry.chamber_dead_volume``): the continuity
  equation's ``V`` is the two chambers in series, ``1/V = 1/V_1(y) + 1/V_2(y)``
  (:func:`effective_volume`), so the oil column's stiffness is
  ``K_B·c_y²·(1/V_1 + 1/V_2)``.  Its energy ``V(y)/(2·K_B)·P_L²`` then also
  changes at constant pressure, by ``½·(dV/dy)·ẏ·P_L²/K_B``: the energy the
  oil entering and leaving at the load pressure carries, which the
  load-pressure model does not otherwise book; the absorbed-energy state takes
  it, ``O(P_L/K_B)`` of the piston's work.
* **Piston weight** (``loads.piston_weight``): :func:`piston_weight_torque`,
  the weight component of the piston and rod along the actuator's axis,
  working through the stroke; its potential :func:`piston_weight_energy`
  integrates that torque (Gauss-Legendre), no second copy of it.

Parameters are packed in :data:`RETRACTION_LAYOUT`, which starts with
:data:`gear_env.physics.actuator.ACTUATOR_LAYOUT`.  Kernels are element-wise.
Each equation is one kernel on scalars (``linkage_of``, :func:`leg_loads`,
``actuator_force_of``, ...): :func:`retraction_derivatives` reads the packed
parameters once and calls them (a kernel taking the parameter vector pays its
reference count on every call), and the kernels taking ``params``
(:func:`linkage`, :func:`retraction_loads_at`, ...) are thin wrappers over
the same scalar kernels for Python callers.
"""

import functools
from typing import NamedTuple

import numpy as np

from gear_env import units
from gear_env._jit import inline_kernel, kernel
from gear_env.params.retraction import LOCK_LIMIT_LOAD_FACTOR, RetractionConfig, RetractionGeometry
from gear_env.physics import actuator as ac
from gear_env.physics._select import select

_R0 = len(ac.ACTUATOR_LAYOUT)
RETRACTION_LAYOUT = ac.ACTUATOR_LAYOUT + (
    "attach_x",  # airframe point relative to the trunnion (m)
    "attach_z",
    "leg_attach_distance",
    "leg_attach_offset",
    "rest_length",  # ℓ(0) (m)
    "leg_inertia",  # about the trunnion, without the piston (kg·m²)
    "first_moment",  # Σ m·d of the leg about the trunnion (kg·m)
    "gravity",  # g·n (m/s²)
    "pitch_attitude",
    "airspeed",
    "air_density",
    "leg_drag_width",  # C_d·A_leg/span (m): drag per unit length per dynamic pressure
    "drag_span",  # trunnion to axle (m)
    "wheel_drag_area",  # C_d·A_wheel (m²)
    "axle_distance",
    "hinge_viscous",
    "hinge_coulomb",
    "hinge_cutoff_rate",
    "up_lock_angle",
    "stop_stiffness",
    "stop_damping",
    "force_input",  # 1.0: command[0] is the piston force (N); 0.0: the servo signal x
    "latch",  # 1.0: the up-lock hook captures and holds the leg (MODEL.md section 9); 0.0: the v0 one-sided stop
    "lock_stiffness",  # N·m/rad
    "lock_damping",  # N·m·s/rad
    "stroke_volumes",  # 1.0: the chamber volumes follow the stroke; 0.0: the actuator's fixed chamber_volume
    "chamber_dead_volume",  # V_d (m³); the actuator's chamber_volume, unused, when the volumes are fixed
    "full_stroke",  # y_up = ℓ(0) − ℓ(θ_up) (m)
    "piston_weight",  # 1.0: the piston's weight along the actuator's axis acts; 0.0: inertia only (v0)
)
(
    ATTACH_X,
    ATTACH_Z,
    LEG_ATTACH_DISTANCE,
    LEG_ATTACH_OFFSET,
    REST_LENGTH,
    LEG_INERTIA,
    FIRST_MOMENT,
    GRAVITY,
    PITCH_ATTITUDE,
    AIRSPEED,
    AIR_DENSITY,
    LEG_DRAG_WIDTH,
    DRAG_SPAN,
    WHEEL_DRAG_AREA,
    AXLE_DISTANCE,
    HINGE_VISCOUS,
    HINGE_COULOMB,
    HINGE_CUTOFF_RATE,
    UP_LOCK_ANGLE,
    STOP_STIFFNESS,
    STOP_DAMPING,
    FORCE_INPUT,
    LATCH,
    LOCK_STIFFNESS,
    LOCK_DAMPING,
    STROKE_VOLUMES,
    CHAMBER_DEAD_VOLUME,
    FULL_STROKE,
    PISTON_WEIGHT,
) = range(_R0, len(RETRACTION_LAYOUT))

RETRACTION_STATE = ("angle", "angle_rate", "load_pressure", "absorbed_energy", "lock_time", "peak_lock_torque")
THETA, OMEGA, PRESSURE, ABSORBED, LOCK_TIME, PEAK_LOCK = range(len(RETRACTION_STATE))
RETRACTION_INPUT = ("servo_input",)  # or "actuator_force" (N) with force_input

#: Rate (1/s) at which ``peak_lock_torque`` closes a gap below ``|τ_lock|`` (the damper's step at the capture):
#: a step closes to 1e-4 in 9 ms, before the impact's peak (a quarter period of the latched leg, 7 ms for the
#: in-service hook, comes after the step has mostly closed); RK4 is stable with it at the 1 ms sub-step.
PEAK_HOLD_RATE = 1000.0
#: A chamber's volume never falls below this fraction of the dead volume (a stop's penetration past the stroke).
MIN_VOLUME_FRACTION = 1e-3

# Gauss-Legendre points on [0, 1] for the drag along the leg (exact for the
# cubic integrand when the cross flow keeps its sign).
_GAUSS_R0, _GAUSS_R1, _GAUSS_R2 = 0.5 - 0.5 * 0.6**0.5, 0.5, 0.5 + 0.5 * 0.6**0.5
_GAUSS_W0, _GAUSS_W1 = 5.0 / 18.0, 8.0 / 18.0
# 16-point Gauss-Legendre on [-1, 1] for the piston weight's potential (smooth integrand: exact to round-off).
_GAUSS16_NODES, _GAUSS16_WEIGHTS = np.polynomial.legendre.leggauss(16)


class LegMassProperties(NamedTuple):
    """Mass properties of the leg about the trunnion (SI)."""

    mass: float  # kg
    first_moment: float  # Σ m·d, kg·m (mass times centre-of-mass distance)
    inertia: float  # kg·m²


def rod_inertia(mass, start, end, outer_diameter, inner_diameter=0.0):
    """Inertia (kg·m²) about the trunnion of a rod along the leg from ``start`` to ``end`` (m).

    A circular tube (solid when ``inner_diameter`` is 0) about an axis
    perpendicular to it: ``m·((r_o² + r_i²)/4 + L²/12) + m·d²`` with ``d`` the
    distance of its middle from the trunnion.
    """
    length = end - start
    middle = 0.5 * (start + end)
    section = 0.25 * ((0.5 * outer_diameter) ** 2 + (0.5 * inner_diameter) ** 2)
    return mass * (section + length**2 / 12.0 + middle**2)


def leg_mass_properties(geometry: RetractionGeometry) -> LegMassProperties:
    """Mass, first moment and inertia of the leg about the trunnion (without the actuator piston).

    Strut tube from the trunnion down, solid piston below it to the axle, the
    axle a solid rod parallel to the trunnion axis at the axle, the wheel a
    uniform disc there.
    """
    g = geometry
    strut_area = 0.25 * np.pi * (g.strut_outer_diameter**2 - g.strut_inner_diameter**2)
    strut_mass = g.strut_density * strut_area * g.strut_length
    piston_mass = g.piston_density * 0.25 * np.pi * g.piston_diameter**2 * g.piston_length
    axle_mass = g.axle_density * 0.25 * np.pi * g.axle_diameter**2 * g.axle_length
    r = g.axle_distance
    inertia = (
        rod_inertia(strut_mass, 0.0, g.strut_length, g.strut_outer_diameter, g.strut_inner_diameter)
        + rod_inertia(piston_mass, g.strut_length, r, g.piston_diameter)
        + axle_mass * (0.5 * (0.5 * g.axle_diameter) ** 2 + r**2)
        + g.wheel_mass * (0.5 * g.wheel_radius**2 + r**2)
    )
    first_moment = (
        strut_mass * 0.5 * g.strut_length
        + piston_mass * (g.strut_length + 0.5 * g.piston_length)
        + (axle_mass + g.wheel_mass) * r
    )
    return LegMassProperties(strut_mass + piston_mass + axle_mass + g.wheel_mass, first_moment, inertia)


def pack_retraction(config: RetractionConfig, force_input: bool = False) -> np.ndarray:
    """The retraction's parameters as a float64 vector in :data:`RETRACTION_LAYOUT` order.

    ``force_input=True`` makes the command the piston force (N) instead of the
    servo signal.
    """
    g, loads = config.geometry, config.loads
    ax = g.airframe_attach_x - g.trunnion_x
    az = g.airframe_attach_z - g.trunnion_z
    rest = float(actuator_length(0.0, ax, az, g.leg_attach_distance, g.leg_attach_offset))
    legs = leg_mass_properties(g)
    span = g.axle_distance
    stroke_volumes = g.chamber_dead_volume is not None
    up_length = float(actuator_length(g.up_lock_angle, ax, az, g.leg_attach_distance, g.leg_attach_offset))
    tail = {
        "attach_x": ax,
        "attach_z": az,
        "leg_attach_distance": g.leg_attach_distance,
        "leg_attach_offset": g.leg_attach_offset,
        "rest_length": rest,
        "leg_inertia": legs.inertia,
        "first_moment": legs.first_moment,
        "gravity": units.STANDARD_GRAVITY * loads.load_factor,
        "pitch_attitude": loads.pitch_attitude,
        "airspeed": loads.airspeed,
        "air_density": loads.air_density,
        "leg_drag_width": loads.leg_drag_coefficient * loads.leg_frontal_area / span,
        "drag_span": span,
        "wheel_drag_area": loads.wheel_drag_coefficient * loads.wheel_frontal_area,
        "axle_distance": span,
        "hinge_viscous": loads.hinge_viscous,
        "hinge_coulomb": loads.hinge_coulomb,
        "hinge_cutoff_rate": loads.hinge_cutoff_rate,
        "up_lock_angle": g.up_lock_angle,
        "stop_stiffness": g.stop_stiffness,
        "stop_damping": g.stop_damping,
        "force_input": 1.0 if force_input else 0.0,
        "latch": 1.0 if g.latch else 0.0,
        "lock_stiffness": g.lock_stiffness,
        "lock_damping": g.lock_damping,
        "stroke_volumes": 1.0 if stroke_volumes else 0.0,
        "chamber_dead_volume": g.chamber_dead_volume if stroke_volumes else config.actuator.chamber_volume,
        "full_stroke": rest - up_length,
        "piston_weight": 1.0 if loads.piston_weight else 0.0,
    }
    names = RETRACTION_LAYOUT[_R0:]
    return np.concatenate([ac.pack_actuator(config.actuator), np.array([tail[name] for name in names])])


# --- kinematics -------------------------------------------------------------


@inline_kernel
def leg_point(theta, distance, offset):
    """Position ``(x, z)`` (m, from the trunnion) of the leg point ``distance`` along and ``offset`` normal."""
    s = np.sin(theta)
    c = np.cos(theta)
    return distance * s + offset * c, -distance * c + offset * s


@inline_kernel
def actuator_length(theta, attach_x, attach_z, distance, offset):
    """``ℓ(θ) = |B(θ) − A|`` (m)."""
    bx, bz = leg_point(theta, distance, offset)
    return np.sqrt((bx - attach_x) ** 2 + (bz - attach_z) ** 2)


@inline_kernel
def actuator_length_rate(theta, attach_x, attach_z, distance, offset):
    """``dℓ/dθ = −A·B'(θ)/ℓ`` (m/rad), closed form (``B·B' = 0`` for a rotation)."""
    s = np.sin(theta)
    c = np.cos(theta)
    dbx = distance * c - offset * s
    dbz = distance * s + offset * c
    return -(attach_x * dbx + attach_z * dbz) / actuator_length(theta, attach_x, attach_z, distance, offset)


@inline_kernel
def actuator_length_second(theta, attach_x, attach_z, distance, offset):
    """``d²ℓ/dθ² = (A·B − ℓ'²)/ℓ`` (m/rad²), from differentiating ``ℓ·ℓ' = −A·B'`` (``B'' = −B``)."""
    bx, bz = leg_point(theta, distance, offset)
    length = actuator_length(theta, attach_x, attach_z, distance, offset)
    rate = actuator_length_rate(theta, attach_x, attach_z, distance, offset)
    return (attach_x * bx + attach_z * bz - rate**2) / length


@kernel
def linkage(theta, params):
    """``(ℓ, ℓ', ℓ'')`` of the packed parameters' linkage at ``θ``."""
    return linkage_of(
        theta, params[..., ATTACH_X], params[..., ATTACH_Z], params[..., LEG_ATTACH_DISTANCE],
        params[..., LEG_ATTACH_OFFSET],
    )  # fmt: skip


@inline_kernel
def linkage_of(theta, attach_x, attach_z, distance, offset):
    """``(ℓ, ℓ', ℓ'')`` of a linkage at ``θ``, on scalars."""
    return (
        actuator_length(theta, attach_x, attach_z, distance, offset),
        actuator_length_rate(theta, attach_x, attach_z, distance, offset),
        actuator_length_second(theta, attach_x, attach_z, distance, offset),
    )


# --- loads ------------------------------------------------------------------


@inline_kernel
def gravity_torque(theta, first_moment, gravity, pitch_attitude):
    """``−m·d·g·n·sin(θ + γ)`` (N·m): gravity, turned aft by the nose-up pitch, resists a forward swing."""
    return -first_moment * gravity * np.sin(theta + pitch_attitude)


@kernel
def gravity_energy(theta, first_moment, gravity, pitch_attitude):
    """Potential of :func:`gravity_torque`, ``−m·d·g·n·cos(θ + γ)`` (J)."""
    return -first_moment * gravity * np.cos(theta + pitch_attitude)


@inline_kernel
def leg_drag_torque(theta, theta_rate, airspeed, air_density, drag_width, span):
    """Cross-flow drag on the leg about the trunnion (N·m).

    The air moves aft at ``V`` past a leg point at radius ``r`` moving at
    ``r·θ̇`` along ``(cos θ, sin θ)``; the normal component of the relative flow is
    ``u = −V·cos θ − r·θ̇`` and the force per length ``½·ρ·C_d·D·|u|·u``.  Its
    moment ``∫ r·½ρ·C_d·D·|u|·u dr`` over the span by 3-point Gauss-Legendre.
    """
    normal_wind = -airspeed * np.cos(theta)
    r0 = _GAUSS_R0 * span
    r1 = _GAUSS_R1 * span
    r2 = _GAUSS_R2 * span
    u0 = normal_wind - r0 * theta_rate
    u1 = normal_wind - r1 * theta_rate
    u2 = normal_wind - r2 * theta_rate
    torque = span * (
        _GAUSS_W0 * r0 * np.abs(u0) * u0 + _GAUSS_W1 * r1 * np.abs(u1) * u1 + _GAUSS_W0 * r2 * np.abs(u2) * u2
    )
    return 0.5 * air_density * drag_width * torque


@inline_kernel
def wheel_drag_torque(theta, theta_rate, airspeed, air_density, drag_area, axle_distance):
    """Drag of the wheel at the axle (N·m): ``R·½ρ·C_dA·|v|·(v·t̂)`` with ``v`` the relative wind there."""
    c = np.cos(theta)
    s = np.sin(theta)
    vx = -airspeed - axle_distance * theta_rate * c
    vz = -axle_distance * theta_rate * s
    speed = np.sqrt(vx**2 + vz**2)
    return axle_distance * 0.5 * air_density * drag_area * speed * (vx * c + vz * s)


@inline_kernel
def hinge_friction_torque(theta_rate, viscous, coulomb, cutoff_rate):
    """Viscous plus Coulomb hinge friction, the Coulomb part viscous below ``cutoff_rate`` (N·m)."""
    return -viscous * theta_rate - coulomb * np.minimum(1.0, np.maximum(-1.0, theta_rate / cutoff_rate))


@inline_kernel
def down_stop_torques(theta, theta_rate, stiffness, damping):
    """``(τ, τ_spring)`` of the down-lock stop (``θ < 0``), a stiff spring-damper that only pushes back (N·m)."""
    below = theta < 0.0
    return -np.minimum(0.0, stiffness * theta + damping * theta_rate) * below, -stiffness * theta * below


@inline_kernel
def up_stop_torques(theta, theta_rate, up_lock_angle, stiffness, damping):
    """``(τ, τ_spring)`` of the one-sided up-lock stop (``θ > θ_up``), as the down-lock's (N·m)."""
    above = theta > up_lock_angle
    up = -np.maximum(0.0, stiffness * (theta - up_lock_angle) + damping * theta_rate) * above
    return up, -stiffness * (theta - up_lock_angle) * above


@kernel
def stop_torques(theta, theta_rate, up_lock_angle, stiffness, damping):
    """``(τ_stop, τ_spring)`` of the down-lock (``θ < 0``) and up-lock (``θ > θ_up``) stops (N·m).

    Stiff spring-dampers that only push back, like the strut's end stops;
    ``τ_spring`` is the spring part alone, for the energy balance.
    """
    down, down_spring = down_stop_torques(theta, theta_rate, stiffness, damping)
    up, up_spring = up_stop_torques(theta, theta_rate, up_lock_angle, stiffness, damping)
    return down + up, down_spring + up_spring


@inline_kernel
def lock_torques(theta, theta_rate, up_lock_angle, stiffness, damping):
    """``(τ_lock, τ_spring)`` of the latched up-lock hook: a bilateral spring-damper about ``θ_up`` (N·m)."""
    spring = -stiffness * (theta - up_lock_angle)
    return spring - damping * theta_rate, spring


@inline_kernel
def is_latched(latch, lock_time):
    """Whether the hook holds the leg from the packed ``latch`` flag and the ``lock_time`` state (bool)."""
    return (latch > 0.0) & (lock_time > 0.0)


@kernel
def latched(state, params):
    """Whether the up-lock hook holds the leg: the latch is fitted and ``lock_time > 0`` (bool)."""
    return is_latched(params[..., LATCH], state[..., LOCK_TIME])


@kernel
def lock_torque(state, params):
    """The hook's torque on the leg, ``τ_lock`` (N·m) once latched, 0 before."""
    lock, spring = lock_torques(
        state[..., THETA], state[..., OMEGA], params[..., UP_LOCK_ANGLE], params[..., LOCK_STIFFNESS],
        params[..., LOCK_DAMPING],
    )  # fmt: skip
    return select(latched(state, params), lock, 0.0)


@inline_kernel
def piston_weight_torque_of(theta, attach_x, attach_z, distance, offset, gravity, pitch_attitude, piston_mass):
    """:func:`piston_weight_torque` on scalars (N·m)."""
    bx, bz = leg_point(theta, distance, offset)
    length = actuator_length(theta, attach_x, attach_z, distance, offset)
    rate = actuator_length_rate(theta, attach_x, attach_z, distance, offset)
    along = -gravity * (np.sin(pitch_attitude) * (attach_x - bx) + np.cos(pitch_attitude) * (attach_z - bz)) / length
    return -piston_mass * along * rate


@kernel
def piston_weight_torque(theta, params):
    """The piston and rod's weight along the actuator's axis, as a torque on the leg (N·m).

    ``F_w = M_a·(g_b·û)`` along the stroke, with ``g_b = g·n·(−sin γ, −cos γ)``
    gravity in body axes and ``û = (A − B)/ℓ`` the direction the rod end ``B``
    moves relative to the cylinder as the stroke grows; it works through
    ``dy/dθ = −ℓ'``, so ``τ_w = −F_w·ℓ'``.
    """
    return piston_weight_torque_of(
        theta,
        params[..., ATTACH_X],
        params[..., ATTACH_Z],
        params[..., LEG_ATTACH_DISTANCE],
        params[..., LEG_ATTACH_OFFSET],
        params[..., GRAVITY],
        params[..., PITCH_ATTITUDE],
        params[..., ac.MASS],
    )


@inline_kernel
def chamber_volumes_of(stroke, dead_volume, piston_area, full_stroke):
    """:func:`chamber_volumes` on scalars (m³)."""
    floor = MIN_VOLUME_FRACTION * dead_volume
    return (
        np.maximum(dead_volume + piston_area * stroke, floor),
        np.maximum(dead_volume + piston_area * (full_stroke - stroke), floor),
    )


@kernel
def chamber_volumes(stroke, params):
    """``(V_1, V_2)`` (m³): the dead volume plus the piston area times each chamber's length.

    ``V_1 = V_d + c_y·y`` fills as the leg retracts, ``V_2 = V_d + c_y·(y_up − y)``
    empties; each at least :data:`MIN_VOLUME_FRACTION` of ``V_d``.
    """
    return chamber_volumes_of(
        stroke, params[..., CHAMBER_DEAD_VOLUME], params[..., ac.PISTON_AREA], params[..., FULL_STROKE]
    )


@inline_kernel
def effective_volume_of(stroke, stroke_volumes, dead_volume, piston_area, full_stroke, chamber_volume):
    """:func:`effective_volume` on scalars (m³)."""
    v1, v2 = chamber_volumes_of(stroke, dead_volume, piston_area, full_stroke)
    return select(stroke_volumes > 0.0, 1.0 / (1.0 / v1 + 1.0 / v2), chamber_volume)


@kernel
def effective_volume(stroke, params):
    """``V`` of the continuity equation (m³): ``1/(1/V_1 + 1/V_2)`` when the volumes follow the stroke, else fixed.

    Merritt's ``V_t/4`` of a symmetric cylinder is this at mid-stroke; near either end the emptying chamber
    stiffens the column.
    """
    return effective_volume_of(
        stroke,
        params[..., STROKE_VOLUMES],
        params[..., CHAMBER_DEAD_VOLUME],
        params[..., ac.PISTON_AREA],
        params[..., FULL_STROKE],
        params[..., ac.CHAMBER_VOLUME],
    )


@inline_kernel
def effective_volume_slope_of(stroke, stroke_volumes, dead_volume, piston_area, full_stroke):
    """``dV/dy`` (m³/m) of :func:`effective_volume` (0 with fixed volumes): ``V²·c_y·(1/V_1² − 1/V_2²)``, on
    scalars."""
    v1, v2 = chamber_volumes_of(stroke, dead_volume, piston_area, full_stroke)
    volume = 1.0 / (1.0 / v1 + 1.0 / v2)
    return select(stroke_volumes > 0.0, volume**2 * piston_area * (1.0 / v1**2 - 1.0 / v2**2), 0.0)


@kernel
def retraction_loads(theta, theta_rate, params):
    """``(τ_gravity, τ_drag, τ_hinge, τ_stop, τ_stop_spring)`` on the leg (N·m), unlatched; drag of leg and wheel."""
    return retraction_loads_at(theta, theta_rate, False, params)


@inline_kernel
def leg_loads(
    theta, theta_rate, hooked, first_moment, gravity, pitch_attitude, airspeed, air_density, drag_width, span,
    drag_area, axle_distance, hinge_viscous, hinge_coulomb, hinge_cutoff_rate, up_lock_angle, stop_stiffness,
    stop_damping, lock_stiffness, lock_damping,
):  # fmt: skip
    """:func:`retraction_loads_at` on scalars: ``(τ_gravity, τ_drag, τ_hinge, τ_stop, τ_stop_spring)`` (N·m)."""
    weight = gravity_torque(theta, first_moment, gravity, pitch_attitude)
    drag = leg_drag_torque(theta, theta_rate, airspeed, air_density, drag_width, span) + wheel_drag_torque(
        theta, theta_rate, airspeed, air_density, drag_area, axle_distance
    )
    hinge = hinge_friction_torque(theta_rate, hinge_viscous, hinge_coulomb, hinge_cutoff_rate)
    down, down_spring = down_stop_torques(theta, theta_rate, stop_stiffness, stop_damping)
    up, up_spring = up_stop_torques(theta, theta_rate, up_lock_angle, stop_stiffness, stop_damping)
    lock, lock_spring = lock_torques(theta, theta_rate, up_lock_angle, lock_stiffness, lock_damping)
    stop = down + select(hooked, lock, up)
    spring = down_spring + select(hooked, lock_spring, up_spring)
    return weight, drag, hinge, stop, spring


@kernel
def retraction_loads_at(theta, theta_rate, hooked, params):
    """:func:`retraction_loads` with the latch's state: ``hooked`` (bool), the hook replaces the up-lock stop.

    ``τ_stop`` and ``τ_stop_spring`` are then the down-lock stop's plus the hook's (:func:`lock_torques`).
    """
    return leg_loads(
        theta,
        theta_rate,
        hooked,
        params[..., FIRST_MOMENT],
        params[..., GRAVITY],
        params[..., PITCH_ATTITUDE],
        params[..., AIRSPEED],
        params[..., AIR_DENSITY],
        params[..., LEG_DRAG_WIDTH],
        params[..., DRAG_SPAN],
        params[..., WHEEL_DRAG_AREA],
        params[..., AXLE_DISTANCE],
        params[..., HINGE_VISCOUS],
        params[..., HINGE_COULOMB],
        params[..., HINGE_CUTOFF_RATE],
        params[..., UP_LOCK_ANGLE],
        params[..., STOP_STIFFNESS],
        params[..., STOP_DAMPING],
        params[..., LOCK_STIFFNESS],
        params[..., LOCK_DAMPING],
    )


@kernel
def weight_torque(theta, params):
    """:func:`piston_weight_torque` when the piston weighs (``loads.piston_weight``), else 0 (N·m)."""
    return select(params[..., PISTON_WEIGHT] > 0.0, piston_weight_torque(theta, params), 0.0)


# --- coupled dynamics -------------------------------------------------------


@inline_kernel
def actuator_force_of(
    theta, omega, pressure, command, attach_x, attach_z, distance, offset, rest_length, piston_area, damping,
    load_stiffness, load_force, force_input,
):  # fmt: skip
    """``(F, y, ẏ, ℓ', ℓ'')``: :func:`actuator_force` on scalars, with the linkage's slopes."""
    length, rate, second = linkage_of(theta, attach_x, attach_z, distance, offset)
    stroke = rest_length - length
    stroke_rate = -rate * omega
    hydraulic = ac.piston_force_of(stroke, stroke_rate, pressure, piston_area, damping, load_stiffness, load_force)
    return force_input * command + (1.0 - force_input) * hydraulic, stroke, stroke_rate, rate, second


@kernel
def actuator_force(state, params, command):
    """``(F, y, ẏ)``: the piston force along the actuator (N, positive pulling), stroke (m) and its rate (m/s)."""
    force, stroke, stroke_rate, rate, second = actuator_force_of(
        state[..., THETA], state[..., OMEGA], state[..., PRESSURE], command[..., 0], params[..., ATTACH_X],
        params[..., ATTACH_Z], params[..., LEG_ATTACH_DISTANCE], params[..., LEG_ATTACH_OFFSET],
        params[..., REST_LENGTH], params[..., ac.PISTON_AREA], params[..., ac.DAMPING], params[..., ac.LOAD_STIFFNESS],
        params[..., ac.LOAD_FORCE], params[..., FORCE_INPUT],
    )  # fmt: skip
    return force, stroke, stroke_rate


@kernel
def retraction_derivatives(state, params, command, out):
    """Write ``d(state)/dt`` of the coupled actuator and leg into ``out``.

    The parameters are read here and the equations called on scalars: a kernel taking the parameter
    vector pays its reference count on every call, several times per derivative.
    """
    theta = state[..., THETA]
    omega = state[..., OMEGA]
    pressure = state[..., PRESSURE]
    u = command[..., 0]
    hooked = is_latched(params[..., LATCH], state[..., LOCK_TIME])
    up_angle = params[..., UP_LOCK_ANGLE]
    k_lock = params[..., LOCK_STIFFNESS]
    c_lock = params[..., LOCK_DAMPING]
    gravity_n = params[..., GRAVITY]
    pitch = params[..., PITCH_ATTITUDE]
    piston = params[..., ac.MASS]
    bulk_modulus = params[..., ac.BULK_MODULUS]
    area = params[..., ac.PISTON_AREA]
    force, stroke, stroke_rate, rate, second = actuator_force_of(
        theta, omega, pressure, u, params[..., ATTACH_X], params[..., ATTACH_Z], params[..., LEG_ATTACH_DISTANCE],
        params[..., LEG_ATTACH_OFFSET], params[..., REST_LENGTH], area, params[..., ac.DAMPING],
        params[..., ac.LOAD_STIFFNESS], params[..., ac.LOAD_FORCE], params[..., FORCE_INPUT],
    )  # fmt: skip
    gravity, drag, hinge, stop, spring = leg_loads(
        theta, omega, hooked, params[..., FIRST_MOMENT], gravity_n, pitch, params[..., AIRSPEED],
        params[..., AIR_DENSITY], params[..., LEG_DRAG_WIDTH], params[..., DRAG_SPAN], params[..., WHEEL_DRAG_AREA],
        params[..., AXLE_DISTANCE], params[..., HINGE_VISCOUS], params[..., HINGE_COULOMB],
        params[..., HINGE_CUTOFF_RATE], up_angle, params[..., STOP_STIFFNESS], params[..., STOP_DAMPING], k_lock,
        c_lock,
    )  # fmt: skip
    weight = select(
        params[..., PISTON_WEIGHT] > 0.0,
        piston_weight_torque_of(
            theta, params[..., ATTACH_X], params[..., ATTACH_Z], params[..., LEG_ATTACH_DISTANCE],
            params[..., LEG_ATTACH_OFFSET], gravity_n, pitch, piston,
        ),
        0.0,
    )  # fmt: skip
    inertia = params[..., LEG_INERTIA] + piston * rate**2
    acceleration = (
        -force * rate + gravity + drag + hinge + stop - piston * rate * second * omega**2 + weight
    ) / inertia
    out[..., THETA] = omega
    out[..., OMEGA] = acceleration
    hydraulic = 1.0 - params[..., FORCE_INPUT]
    x = ac.clamp_input(u)
    stroke_volumes = params[..., STROKE_VOLUMES]
    dead = params[..., CHAMBER_DEAD_VOLUME]
    full = params[..., FULL_STROKE]
    volume = effective_volume_of(stroke, stroke_volumes, dead, area, full, params[..., ac.CHAMBER_VOLUME])
    q = ac.valve_flow_of(
        x, pressure, params[..., ac.MODEL_TURBULENT], params[..., ac.FLOW_GAIN],
        params[..., ac.FLOW_PRESSURE_COEFFICIENT], params[..., ac.DISCHARGE_COEFFICIENT], params[..., ac.PORT_AREA],
        params[..., ac.SUPPLY_PRESSURE], params[..., ac.OIL_DENSITY], params[..., ac.TRANSITION_PRESSURE],
    )  # fmt: skip
    pressure_rate, relief = ac.continuity_rates(
        q, pressure, stroke_rate, volume, params[..., ac.LEAKAGE_COEFFICIENT], area, bulk_modulus,
        params[..., ac.SUPPLY_PRESSURE], params[..., ac.RELIEF_BAND],
    )  # fmt: skip
    out[..., PRESSURE] = hydraulic * pressure_rate
    # Energy leaving the system: dissipation minus the work of valve, air and a prescribed force.
    losses = (
        params[..., ac.DAMPING] * stroke_rate**2
        + params[..., ac.LEAKAGE_COEFFICIENT] * pressure**2
        + pressure * relief
        - pressure * q
    )
    # With the volumes following the stroke, the oil's energy V(y)/(2·K_B)·P_L² also changes at constant pressure.
    slope = effective_volume_slope_of(stroke, stroke_volumes, dead, area, full)
    carried = select(stroke_volumes > 0.0, -0.5 * slope * stroke_rate / bulk_modulus * pressure**2, 0.0)
    out[..., ABSORBED] = (
        -(drag + hinge + stop - spring) * omega
        + hydraulic * losses
        - params[..., FORCE_INPUT] * u * stroke_rate
        + carried
    )
    # The latch: the time since the hook closed, and the peak-hold of |τ_lock|.
    fitted = params[..., LATCH] > 0.0
    out[..., LOCK_TIME] = select(fitted & ((theta >= up_angle) | (state[..., LOCK_TIME] > 0.0)), 1.0, 0.0)
    lock, lock_spring = lock_torques(theta, omega, up_angle, k_lock, c_lock)
    magnitude = np.abs(lock)
    peak = state[..., PEAK_LOCK]
    rising = select(magnitude >= peak, np.maximum(0.0, np.sign(lock) * (-k_lock * omega - c_lock * acceleration)), 0.0)
    out[..., PEAK_LOCK] = select(hooked, rising + PEAK_HOLD_RATE * np.maximum(0.0, magnitude - peak), 0.0)


@kernel
def retraction_stiffness_rate(state, params, command):
    """Fastest rate (1/s) of the coupled model, a sum of bounds, for the integrator's sub-steps.

    The oil column on the leg's inertia ``√((K_B·c_y²/V + K)·ℓ'²/I_eff)``, the
    stops ``√(k/I_eff) + c/I_eff``, hinge, drag and piston damping, and the
    pressure's own decay and relief-valve rates; latched, the hook's
    ``√(k_lock/I_eff) + c_lock/I_eff`` and the peak-hold's :data:`PEAK_HOLD_RATE`.
    """
    theta = state[..., THETA]
    omega = state[..., OMEGA]
    length, rate, second = linkage(theta, params)
    inertia = params[..., LEG_INERTIA] + params[..., ac.MASS] * rate**2
    hydraulic = 1.0 - params[..., FORCE_INPUT]
    volume = effective_volume(params[..., REST_LENGTH] - length, params)
    oil = params[..., ac.BULK_MODULUS] * params[..., ac.PISTON_AREA] ** 2 / volume
    column = np.sqrt(hydraulic * (oil + params[..., ac.LOAD_STIFFNESS]) * rate**2 / inertia)
    stops = np.sqrt(params[..., STOP_STIFFNESS] / inertia) + params[..., STOP_DAMPING] / inertia
    span = params[..., DRAG_SPAN]
    wind = np.abs(params[..., AIRSPEED]) + span * np.abs(omega)
    drag = (
        params[..., AIR_DENSITY]
        * wind
        * (params[..., LEG_DRAG_WIDTH] * span**3 / 3.0 + params[..., WHEEL_DRAG_AREA] * params[..., AXLE_DISTANCE] ** 2)
    )
    hinge = params[..., HINGE_VISCOUS] + params[..., HINGE_COULOMB] / params[..., HINGE_CUTOFF_RATE]
    damping = (hinge + drag + params[..., ac.DAMPING] * rate**2) / inertia
    x = ac.clamp_input(command[..., 0])
    pressure = hydraulic * ac.hydraulic_rates_in(x, state[..., PRESSURE], -rate * omega, params, volume)
    lock = select(
        latched(state, params),
        np.sqrt(params[..., LOCK_STIFFNESS] / inertia) + params[..., LOCK_DAMPING] / inertia + PEAK_HOLD_RATE,
        0.0,
    )
    return column + stops + damping + pressure + lock


# --- Python helpers ---------------------------------------------------------


@kernel
def rest_angle(params):
    """``θ`` at rest on the down-lock: fixed-point iteration of ``k_stop·θ = τ_gravity(θ) + τ_drag(θ) + τ_w(θ)``.

    The stop holds only ``θ ≤ 0``; a load pushing the leg up starts it from 0.  Compiled: a randomized reset
    pays one call, not a Python loop of kernel calls.
    """
    theta = 0.0
    for _ in range(4):
        gravity, drag, hinge, stop, spring = retraction_loads(theta, 0.0, params)
        theta = min(0.0, (gravity + drag + weight_torque(theta, params)) / params[STOP_STIFFNESS])
    return theta


def retraction_initial_state(config: RetractionConfig, params=None) -> np.ndarray:
    """At rest on the down-lock with no load pressure, unlatched: ``θ`` of :func:`rest_angle`."""
    params = pack_retraction(config) if params is None else params
    state = np.zeros(len(RETRACTION_STATE))
    state[THETA] = rest_angle(np.ascontiguousarray(params, dtype=float))
    return state


def piston_weight_energy(theta, params) -> np.ndarray:
    """Potential (J) of :func:`piston_weight_torque`, ``−∫₀^θ τ_w dθ``, by 16-point Gauss-Legendre (any axes)."""
    theta = np.asarray(theta, dtype=float)
    params = np.asarray(params, dtype=float)
    nodes = 0.5 * theta[..., None] * (_GAUSS16_NODES + 1.0)
    if params.ndim > 1:
        params = np.ascontiguousarray(np.broadcast_to(params[..., None, :], nodes.shape + params.shape[-1:]))
    torque = piston_weight_torque(np.ascontiguousarray(nodes), params)
    return -0.5 * theta * np.sum(_GAUSS16_WEIGHTS * torque, axis=-1)


def retraction_energy(state, params) -> np.ndarray:
    """Stored energy plus absorbed energy (J) of retraction states (any leading axes).

    Kinetic ``½·(I + M_a·ℓ'²)·θ̇²``, gravity, oil column ``V/(2·K_B)·P_L²`` (``V`` of
    :func:`effective_volume`), load spring and load force ``½·K·y² + F_load·y`` (not with a prescribed force),
    stop springs (latched: the down-lock's and the hook's ``½·k_lock·(θ − θ_up)²``),
    the piston's weight when it weighs, and the absorbed energy state: constant
    for exact integration.  The hook closes at ``θ ≥ θ_up`` where the stop's
    spring holds ``½·k_stop·(θ − θ_up)²``: the switch steps the stored energy by
    ``½·(k_lock − k_stop)·(θ − θ_up)²``, a sub-step's penetration (below 1 J).
    """
    state = np.asarray(state, dtype=float)
    params = np.asarray(params, dtype=float)
    theta = state[..., THETA]
    length, rate, second = linkage(theta, params)
    inertia = params[..., LEG_INERTIA] + params[..., ac.MASS] * rate**2
    kinetic = 0.5 * inertia * state[..., OMEGA] ** 2
    potential = gravity_energy(theta, params[..., FIRST_MOMENT], params[..., GRAVITY], params[..., PITCH_ATTITUDE])
    stroke = params[..., REST_LENGTH] - length
    volume = effective_volume(stroke, params)
    oil = 0.5 * volume / params[..., ac.BULK_MODULUS] * state[..., PRESSURE] ** 2
    # A prescribed piston force replaces the hydraulic one with its load spring and load force (actuator_force_of).
    hydraulic = 1.0 - params[..., FORCE_INPUT]
    spring = hydraulic * (0.5 * params[..., ac.LOAD_STIFFNESS] * stroke**2 + params[..., ac.LOAD_FORCE] * stroke)
    k = params[..., STOP_STIFFNESS]
    up = params[..., UP_LOCK_ANGLE]
    unlatched = 0.5 * k * (np.minimum(theta, 0.0) ** 2 + np.maximum(theta - up, 0.0) ** 2)
    hooked = 0.5 * k * np.minimum(theta, 0.0) ** 2 + 0.5 * params[..., LOCK_STIFFNESS] * (theta - up) ** 2
    stops = np.where(latched(state, params), hooked, unlatched)
    weight = np.where(params[..., PISTON_WEIGHT] > 0.0, piston_weight_energy(theta, params), 0.0)
    return kinetic + potential + oil + spring + stops + state[..., ABSORBED] + weight


def lock_torque_limit(config: RetractionConfig) -> float:
    """The up-lock hook's design limit torque (N·m): ``geometry.lock_torque_limit``, or by default the stowed leg's
    weight moment at the F-15's limit load factor, ``m·d·g·7.33``
    (:data:`gear_env.params.retraction.LOCK_LIMIT_LOAD_FACTOR`).

    Why: the hook is sized to hold the stowed gear through the aircraft's limit manoeuvre (its inertia load,
    the worst orientation, ``sin = 1``); an arrival that loads it more makes the retraction, not the
    manoeuvre, the hook's design case.  5.94 kN·m for the default leg (82.6 kg·m of first moment): 5.9 kN at a
    roller 1 m from the trunnion.
    """
    if config.geometry.lock_torque_limit is not None:
        return float(config.geometry.lock_torque_limit)
    moment = leg_mass_properties(config.geometry).first_moment
    return float(moment * units.STANDARD_GRAVITY * LOCK_LIMIT_LOAD_FACTOR)


def retraction_energy_residual(state, params) -> np.ndarray:
    """:func:`retraction_energy` minus its value at the first entry along axis 0 (J)."""
    energy = retraction_energy(state, params)
    return energy - energy[0]


def _angle_at_length(length_target, params, up_lock_angle):
    """``θ`` in ``[0, θ_up]`` with ``ℓ(θ) = length_target`` of the packed parameters' linkage."""
    return _angle_at_length_of(length_target, _linkage_row(params), up_lock_angle)


def _angle_at_length_of(length_target, linkage_row, up_lock_angle):
    """``θ`` in ``[0, θ_up]`` with ``ℓ(θ) = length_target`` by bisection (``ℓ`` decreases strictly there)."""
    target = np.asarray(length_target, dtype=float)
    low = np.zeros_like(target)
    high = np.full_like(target, up_lock_angle)
    for _ in range(60):
        middle = 0.5 * (low + high)
        length, _, _ = linkage_of(middle, *linkage_row)
        longer = length > target
        low = np.where(longer, middle, low)
        high = np.where(longer, high, middle)
    return 0.5 * (low + high)


def _linkage_row(params) -> tuple:
    """``(A_x, A_z, a, n)`` of packed parameters, as floats (a cache key)."""
    return tuple(float(params[k]) for k in (ATTACH_X, ATTACH_Z, LEG_ATTACH_DISTANCE, LEG_ATTACH_OFFSET))


def _constant_speed_kinematics(linkage_row, rest_length, up_lock_angle, nominal_time, time):
    """``(v, y, θ, ℓ', ℓ'')`` of the actuator shortening at constant speed ``v`` from ``ℓ(0)`` to ``ℓ(θ_up)``."""
    final_length, _, _ = linkage_of(up_lock_angle, *linkage_row)
    speed = (rest_length - float(final_length)) / nominal_time
    stroke = speed * time
    theta = _angle_at_length_of(rest_length - stroke, linkage_row, up_lock_angle)
    length, rate, second = linkage_of(theta, *linkage_row)
    return speed, stroke, theta, rate, second


@functools.lru_cache(maxsize=256)
def _sampled_kinematics(linkage_row, rest_length, up_lock_angle, nominal_time, n_points):
    """:func:`_constant_speed_kinematics` at ``n_points`` times over the nominal time, cached (read-only arrays).

    Why: the linkage depends on the geometry alone, which a randomized reset keeps; the bisection for ``θ``
    was nearly all of a reference path's cost (2.5 ms), the loads of the episode's flight condition are not.
    """
    time = np.linspace(0.0, nominal_time, n_points)
    values = _constant_speed_kinematics(linkage_row, rest_length, up_lock_angle, nominal_time, time)
    for array in (time, *values[1:]):
        array.flags.writeable = False
    return (time, *values)


def _inverse_dynamics(params, time, speed, stroke, theta, rate, second) -> dict:
    """:func:`constant_velocity_retraction`'s arrays from the kinematics and the loads of ``params``."""
    theta_rate = -speed / rate
    theta_acceleration = -(speed**2) * second / rate**3
    gravity, drag, hinge, stop, spring = retraction_loads(theta, theta_rate, params)
    weight = weight_torque(theta, params)
    force = (params[LEG_INERTIA] * theta_acceleration - gravity - drag - hinge - weight) / (-rate)
    return {
        "time": time,
        "angle": theta,
        "angle_rate": theta_rate,
        "angle_acceleration": theta_acceleration,
        "stroke": stroke,
        "stroke_rate": np.full_like(time, speed),
        "actuator_force": force,
        "gravity_torque": gravity,
        "drag_torque": drag,
        "hinge_torque": hinge,
    }


def constant_velocity_retraction(config: RetractionConfig, time) -> dict:
    """The paper's experiment: the actuator shortens at constant speed from ``ℓ(0)`` to ``ℓ(θ_up)`` in ``nominal_time``.

    Inverse dynamics at each ``time`` (s, clipped to ``[0, nominal_time]``):
    ``θ`` from ``ℓ(θ) = ℓ(0) − v·t``, ``θ̇ = −v/ℓ'``, ``θ̈ = −v²·ℓ''/ℓ'³``, and the
    actuator force ``F = (I·θ̈ − τ_gravity − τ_drag − τ_hinge − τ_w)/(−ℓ')`` (N) with the
    leg's inertia (``τ_w`` the piston's weight when it weighs, else 0); the piston,
    moving at constant speed, needs no force.
    Returns arrays ``time, angle, angle_rate, angle_acceleration, stroke,
    stroke_rate, actuator_force, gravity_torque, drag_torque, hinge_torque``.
    """
    params = pack_retraction(config)
    time = np.clip(np.asarray(time, dtype=float), 0.0, config.nominal_time)
    kinematics = _constant_speed_kinematics(
        _linkage_row(params), params[REST_LENGTH], config.geometry.up_lock_angle, config.nominal_time, time
    )
    return _inverse_dynamics(params, time, *kinematics)


def reference_path(config: RetractionConfig, n_points: int = 201, params=None):
    """The force-displacement path to track, ``(stroke, force)`` arrays (m, N).

    ``config.reference_table`` when given (a measured path), else the
    constant-velocity retraction over the nominal time sampled at ``n_points``
    (its linkage kinematics cached by geometry, the loads computed for ``config``;
    ``params``, ``pack_retraction(config)`` when the caller has it).
    """
    if config.reference_table is not None:
        stroke, force = (np.asarray(column, dtype=float) for column in config.reference_table)
        return stroke, force
    params = pack_retraction(config) if params is None else params
    kinematics = _sampled_kinematics(
        _linkage_row(params), float(params[REST_LENGTH]), config.geometry.up_lock_angle, config.nominal_time, n_points
    )
    path = _inverse_dynamics(params, *kinematics)
    return path["stroke"].copy(), path["actuator_force"]


def reference_force(config: RetractionConfig, stroke, n_points: int = 201):
    """``F_ref(y)`` (N) at ``stroke`` (m), linear interpolation of :func:`reference_path`."""
    path_stroke, path_force = reference_path(config, n_points)
    return np.interp(stroke, path_stroke, path_force)
