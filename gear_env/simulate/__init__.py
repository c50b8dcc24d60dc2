"""The paper's loading conditions as simulation functions, each returning a :class:`Trajectory`."""

from gear_env.simulate.strut import constant_velocity, drop_test, drop_tests, lumped_mass, static_stroke
from gear_env.simulate.trajectory import Trajectory

__all__ = ["Trajectory", "constant_velocity", "drop_test", "drop_tests", "lumped_mass", "static_stroke"]
