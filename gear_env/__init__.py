"""gear_env: Gymnasium environments and a validated physics core for landing-gear control.

``import gear_env`` is light: NumPy, numba and the parameter dataclasses; no
torch, no stable-baselines3.
"""

from gear_env import presets, units
from gear_env.params import DropParams, DropTestConfig, StrutParams, TireParams

__version__ = "0.1.0"

__all__ = ["DropParams", "DropTestConfig", "StrutParams", "TireParams", "presets", "units", "__version__"]
