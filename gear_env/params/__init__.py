"""Parameter dataclasses, frozen and in SI units, validated where they are made."""

from gear_env.params.actuator import ACTUATOR_MODELS, ActuatorParams, ActuatorTestConfig
from gear_env.params.drop import DropParams, DropTestConfig
from gear_env.params.retraction import RetractionConfig, RetractionGeometry, RetractionLoads
from gear_env.params.strut import FRICTION_MODELS, StrutParams, TireParams

__all__ = [
    "ACTUATOR_MODELS",
    "FRICTION_MODELS",
    "ActuatorParams",
    "ActuatorTestConfig",
    "DropParams",
    "DropTestConfig",
    "RetractionConfig",
    "RetractionGeometry",
    "RetractionLoads",
    "StrutParams",
    "TireParams",
]
