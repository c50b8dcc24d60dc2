"""The paper's loading conditions as simulation functions, each returning a :class:`Trajectory`."""

from gear_env.simulate.retraction import actuator_test, retraction
from gear_env.simulate.strut import constant_velocity, drop_test, drop_tests, lumped_mass, static_stroke
from gear_env.simulate.trajectory import Trajectory

__all__ = [
    "Trajectory",
    "actuator_test",
    "constant_velocity",
    "drop_test",
    "drop_tests",
    "lumped_mass",
    "retraction",
    "static_stroke",
]
