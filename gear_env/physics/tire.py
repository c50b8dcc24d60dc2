"""The tire (MODEL.md section 2): a linear spring-damper that only pushes."""

import numpy as np

from gear_env._jit import kernel
from gear_env.params.strut import TireParams

TIRE_LAYOUT = ("stiffness", "damping")
TIRE_STIFFNESS, TIRE_DAMPING = range(len(TIRE_LAYOUT))


def pack_tire(tire: TireParams) -> np.ndarray:
    """The tire's fields as a float64 vector in :data:`TIRE_LAYOUT` order."""
    return np.array([getattr(tire, name) for name in TIRE_LAYOUT], dtype=np.float64)


@kernel
def tire_force(deflection, deflection_rate, stiffness, damping):
    """``max(0, k_t·δ + c_t·δ̇)`` while ``δ > 0``, else 0 (N); ``δ`` positive into the ground."""
    return np.maximum(0.0, stiffness * deflection + damping * deflection_rate) * (deflection > 0.0)
