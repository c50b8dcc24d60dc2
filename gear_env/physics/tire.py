"""The tire (MODEL.md section 2): a linear spring-damper that only pushes; its drag in service (section 8.5)."""

import numpy as np

from gear_env._jit import inline_kernel
from gear_env.params.strut import TireParams
from gear_env.physics._select import lazy_select, zero

TIRE_LAYOUT = ("stiffness", "damping", "rolling_radius", "wheel_inertia", "peak_friction", "slip_scale")
TIRE_STIFFNESS, TIRE_DAMPING, ROLLING_RADIUS, WHEEL_INERTIA, PEAK_FRICTION, SLIP_SCALE = range(len(TIRE_LAYOUT))

#: The ground speed below which the slip is taken relative to this speed (m/s), MODEL.md 8.5.
SLIP_SPEED_FLOOR = 0.1


def pack_tire(tire: TireParams) -> np.ndarray:
    """The tire's fields as a float64 vector in :data:`TIRE_LAYOUT` order."""
    return np.array([getattr(tire, name) for name in TIRE_LAYOUT], dtype=np.float64)


@inline_kernel
def tire_force(deflection, deflection_rate, stiffness, damping):
    """``max(0, k_t·δ + c_t·δ̇)`` while ``δ > 0``, else 0 (N); ``δ`` positive into the ground."""
    return np.maximum(0.0, stiffness * deflection + damping * deflection_rate) * (deflection > 0.0)


@inline_kernel
def slip(ground_speed, wheel_speed, rolling_radius):
    """``σ = (u − ω·R)/max(u, 0.1 m/s)`` (-): positive while the wheel turns slower than it rolls."""
    return (ground_speed - wheel_speed * rolling_radius) / np.maximum(ground_speed, SLIP_SPEED_FLOOR)


@inline_kernel
def drag_force(ground_speed, wheel_speed, tire_force, rolling_radius, peak_friction, slip_scale):
    """``F_x = μ_max·tanh(σ/σ_0)·F_tire`` (N), aft on the wheel; 0 off the ground or with no speed."""
    return peak_friction * np.tanh(slip(ground_speed, wheel_speed, rolling_radius) / slip_scale) * tire_force


#: ``moving_drag_force(horizontal_speed, *drag_force's arguments)``: :func:`drag_force` while the aircraft moves
#: forward, else exactly 0 (N); on scalars the drag law is skipped when there is no forward speed.
moving_drag_force = lazy_select(drag_force, zero, packed_last=False)
