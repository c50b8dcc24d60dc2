"""Parameter dataclasses, frozen and in SI units, validated where they are made."""

from gear_env.params.drop import DropParams, DropTestConfig
from gear_env.params.strut import FRICTION_MODELS, StrutParams, TireParams

__all__ = ["FRICTION_MODELS", "DropParams", "DropTestConfig", "StrutParams", "TireParams"]
