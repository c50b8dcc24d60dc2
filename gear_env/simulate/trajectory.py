"""The one result type of every simulation in :mod:`gear_env.simulate`."""

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gear_env.physics import integrate


@dataclass(frozen=True)
class Trajectory:
    """Time series in SI units and the figures of merit of one simulation.

    Attributes:
        time: sample times (s), shape ``(T,)``.
        series: named time series, each of shape ``(T,)``, in SI units (the
            name's docs in each simulation function give the unit).
        metrics: scalar results (SI, or as documented by the simulation).

    ``trajectory["stroke"]`` is ``trajectory.series["stroke"]``; ``"gas_temperature" in trajectory`` and
    iterating over it go over the series' names (as a mapping's keys).
    """

    time: np.ndarray
    series: Mapping[str, np.ndarray]
    metrics: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        for name, values in self.series.items():
            if np.shape(values) != np.shape(self.time):
                raise ValueError(f"series {name!r} has shape {np.shape(values)}, time has {np.shape(self.time)}")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.series[name]

    # Without these, ``in`` and iteration fall back to __getitem__(0), __getitem__(1), ...: a KeyError.
    def __contains__(self, name) -> bool:
        return name in self.series

    def __iter__(self):
        return iter(self.series)


def check_finite(states: np.ndarray, where: str, what: str = "non-finite states") -> None:
    """Raise ``FloatingPointError`` (``"<where>: the integration produced <what>"``) if a state is not finite."""
    if not np.all(np.isfinite(states)):
        raise FloatingPointError(
            f"{where}: the integration produced {what} (the plant diverged, or a step needed more than "
            f"{integrate.MAX_SUBSTEPS} RK4 sub-steps)"
        )
