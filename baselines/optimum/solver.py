"""The lowest peak ground force of one drop over piecewise-linear command schedules.

The epigraph problem over the knot values ``u`` (:mod:`baselines.optimum.schedule`) and a level ``z``::

    min z   s.t.   F_g(t_j; u)/W ≤ z   and   s(t_j; u) ≤ s_max·(1 − 1e-6)   at every control step t_j of the window,
                   0 ≤ u_k ≤ 1

is solved by SciPy's SLSQP. ``F_g`` and ``s`` are the package's own simulator
(:func:`gear_env.simulate.drop_tests`): the valve lag and rate limit, the clipping to
``[orifice_area_min, orifice_area_max]`` and every in-service effect of the config, noise-free. The
constraints' Jacobian is a forward difference (backward at the upper bound) in each knot, all ``K + 1``
schedules one simulator batch. The max over the control steps is the figure the benchmark reports
(:func:`gear_env.metrics.drop_metrics` takes it over the same samples), so the epigraph's ``z`` is that figure;
the stroke margin keeps SLSQP's feasibility tolerance from reading as bottoming.

The window is the warm start's first compression and a margin; the solution is then simulated for the
config's whole duration, and that replay's figures are the result.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from baselines.optimum.schedule import hat_basis, step_schedule
from gear_env.metrics import first_compression_end
from gear_env.simulate import drop_tests

__all__ = ["DropProblem", "Solution", "replay", "solve"]

#: The finite-difference step in a knot value (the knots are scaled to ``[0, 1]``).
FD_STEP = 1e-6
#: The stroke limit's relative margin (SLSQP's constraint tolerance must not read as bottoming).
STROKE_MARGIN = 1e-6


@dataclass(frozen=True)
class Solution:
    """An optimized schedule and its full-duration replay.

    Attributes:
        times: knot times (s). values: knot values in ``[0, 1]``.
        peak_ground_force_W, max_stroke, bottomed: the replay's figures (the config's whole duration).
        iterations: SLSQP's iterations. simulated: drops simulated (every member of every batch).
        success: SLSQP's own convergence flag. message: its message.
        compression_end: time (s) of the replay's first stroke maximum (it must fall inside the window).
        window: the optimized window (s).
    """

    times: np.ndarray
    values: np.ndarray
    peak_ground_force_W: float
    max_stroke: float
    bottomed: bool
    iterations: int
    simulated: int
    success: bool
    message: str
    compression_end: float
    window: float


def replay(config, areas: np.ndarray, t_end: float | None = None):
    """The :class:`gear_env.simulate.Trajectory` of ``config`` under the per-step area commands ``areas`` (m²,
    the last one held), to ``t_end`` (default the config's duration)."""
    return drop_tests([config], step_schedule(areas[None], config.time_step), t_end=t_end)[0]


class DropProblem:
    """One drop's epigraph problem: the simulator over a window, the knots' hat basis, cached evaluations.

    Args:
        config: the drop (the plant, noise-free).
        times: knot times (s).
        window: simulated time (s) over which the constraints are taken.
    """

    def __init__(self, config, times: np.ndarray, window: float):
        self.config = config
        self.times = np.asarray(times, dtype=float)
        self.window = float(window)
        dt = config.time_step
        self.num_steps = int(round(self.window / dt)) + 1
        self.basis = hat_basis(self.times, dt, self.num_steps)
        self.area_min = config.strut.orifice_area_min
        self.area_span = config.strut.orifice_area_max - self.area_min
        self.weight = config.drop.weight
        self.stroke_limit = config.strut.max_stroke * (1.0 - STROKE_MARGIN)
        self.simulated = 0
        self._values = {}
        self._jacobians = {}

    def areas(self, values: np.ndarray) -> np.ndarray:
        """Per-step area commands (m²) of knot values ``(B, K)`` or ``(K,)``."""
        return self.area_min + self.area_span * (np.asarray(values) @ self.basis)

    def simulate(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(F_g/W, s/s_limit)``, each ``(B, steps)``, of a batch of knot vectors ``(B, K)``."""
        values = np.atleast_2d(values)
        trajectories = drop_tests(
            [self.config] * len(values),
            step_schedule(self.areas(values), self.config.time_step),
            t_end=(self.num_steps - 1) * self.config.time_step,
        )
        self.simulated += len(values)
        force = np.stack([tr.series["ground_force"] for tr in trajectories]) / self.weight
        stroke = np.stack([tr.series["stroke"] for tr in trajectories]) / self.stroke_limit
        return force, stroke

    def responses(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = values.tobytes()
        if key not in self._values:
            force, stroke = self.simulate(values)
            self._values[key] = force[0], stroke[0]
        return self._values[key]

    def jacobians(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(dF/du, ds/du)``, each ``(steps, K)``: one batch of the base and ``K`` perturbed schedules."""
        key = values.tobytes()
        if key not in self._jacobians:
            step = np.where(values + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
            batch = np.vstack([values, values + np.diag(step)])
            force, stroke = self.simulate(batch)
            self._values[key] = force[0], stroke[0]
            slope = step[:, None]
            self._jacobians[key] = ((force[1:] - force[0]) / slope).T, ((stroke[1:] - stroke[0]) / slope).T
        return self._jacobians[key]

    # The epigraph problem in x = (u, z).

    def constraints(self, x: np.ndarray) -> np.ndarray:
        force, stroke = self.responses(x[:-1])
        return np.concatenate([x[-1] - force, 1.0 - stroke])

    def constraints_jacobian(self, x: np.ndarray) -> np.ndarray:
        force, stroke = self.jacobians(x[:-1])
        ones = np.ones((len(force), 1))
        return np.vstack([np.hstack([-force, ones]), np.hstack([-stroke, 0.0 * ones])])


def solve(problem: DropProblem, start: np.ndarray, max_iterations: int = 200, tolerance: float = 1e-7) -> Solution:
    """SLSQP on ``problem`` from knot values ``start``; the solution replayed over the config's duration."""
    start = np.clip(np.asarray(start, dtype=float), 0.0, 1.0)
    force, _ = problem.responses(start)
    x0 = np.append(start, force.max())
    gradient = np.zeros_like(x0)
    gradient[-1] = 1.0
    result = minimize(
        lambda x: x[-1],
        x0,
        jac=lambda x: gradient,
        method="SLSQP",
        bounds=[(0.0, 1.0)] * len(start) + [(None, None)],
        constraints={"type": "ineq", "fun": problem.constraints, "jac": problem.constraints_jacobian},
        options={"maxiter": max_iterations, "ftol": tolerance},
    )
    values = np.clip(result.x[:-1], 0.0, 1.0)
    trajectory = replay(problem.config, problem.areas(values))
    figures = trajectory.metrics
    contact = int(np.argmax(trajectory.series["ground_force"] > 0.0))
    end = first_compression_end(trajectory.series["stroke_rate"], contact)
    return Solution(
        times=problem.times,
        values=values,
        peak_ground_force_W=float(figures["peak_ground_force_W"]),
        max_stroke=float(figures["max_stroke"]),
        bottomed=bool(figures["bottomed"]),
        iterations=int(result.nit),
        simulated=problem.simulated,
        success=bool(result.success),
        message=str(result.message),
        compression_end=float(trajectory.time[end]),
        window=problem.window,
    )
