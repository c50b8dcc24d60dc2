"""gear_env: Gymnasium environments and a validated physics core for landing-gear control.

``import gear_env`` is light: NumPy, numba, Gymnasium and the parameter
dataclasses; no torch, no stable-baselines3.  It registers the environments
(``gear_env/DropTest-v0``, ...), so ``gym.make("gear_env:gear_env/DropTest-v0")``
works without a prior import.
"""

from gear_env import presets, units
from gear_env.envs import register_envs
from gear_env.params import (
    ActuatorParams,
    ActuatorTestConfig,
    DropParams,
    DropTestConfig,
    RetractionConfig,
    RetractionGeometry,
    RetractionLoads,
    StrutParams,
    TireParams,
)

__version__ = "0.1.0"

register_envs()

__all__ = [
    "ActuatorParams",
    "ActuatorTestConfig",
    "DropParams",
    "DropTestConfig",
    "RetractionConfig",
    "RetractionGeometry",
    "RetractionLoads",
    "StrutParams",
    "TireParams",
    "presets",
    "units",
    "__version__",
]
