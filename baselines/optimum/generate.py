"""The per-drop optimum of a DropTest suite, and its convergence check.

:func:`optimize_suite` runs the benchmark's controllers on the suite's drops
(:func:`baselines.optimum.histories.controller_histories`), then per drop:

1. the warm start is the best controller that did not bottom (the lowest peak; if every one bottomed, the
   lowest peak), its command history replayed on the simulator (which must give the env's peak);
2. the knots span ``SPAN_FACTOR`` times the warm start's first compression (touchdown to the first stroke
   maximum, from ``t = 0``: the drops start at or just above the ground), the constraints a window of
   ``WINDOW_FACTOR`` times it; the start is the least-squares fit of the history on the knots;
3. SLSQP (:func:`baselines.optimum.solver.solve`) and the full-duration replay of its schedule;
4. the optimum is the lowest of that replay (if it did not bottom) and every controller's exact replay that
   did not bottom, so it is never worse than a controller.

:func:`convergence` re-solves chosen drops from a second start (the passive controller's constant command)
and with the knot spacing halved (``2K − 1`` knots over the same span).
"""

import time
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np

from baselines.optimum.histories import controller_histories, suite_named
from baselines.optimum.schedule import fit_knots, knot_times
from baselines.optimum.solver import DropProblem, replay, solve
from gear_env.metrics import first_compression_end, flat_force_bound

__all__ = ["CHECK_DROPS", "DEFAULT_KNOTS", "SPAN_FACTOR", "WINDOW_FACTOR", "convergence", "optimize_suite"]

DEFAULT_KNOTS = 40
#: The knots' span and the constraints' window, in first compressions of the warm start: the optimum spreads
#: its force over the stroke, so its compression may last longer than the controller's.
SPAN_FACTOR, WINDOW_FACTOR = 1.1, 1.2
#: The drops of the convergence check, by suite: the FAR 25 drops too, whose span from passive to the optimum
#: is the smallest (0.05 W at the limit drop), so that an error of the optimum moves their scores the most.
CHECK_DROPS = {
    "nominal": (0,),
    "far25_limit": (0,),
    "far25_reserve": (0,),
    "monte_carlo": (0, 1, 2),
    "in_service_nominal": (0,),
    "in_service_far25_limit": (0,),
    "in_service_far25_reserve": (0,),
    "in_service_monte_carlo": (0, 1, 2),
}


def _first_compression(trajectory) -> float:
    contact = int(np.argmax(trajectory.series["ground_force"] > 0.0))
    return float(trajectory.time[first_compression_end(trajectory.series["stroke_rate"], contact)])


def _warm_start(config, histories):
    """The warm start's history and its replay's first compression (s); the replays' largest error (W)."""
    feasible = [h for h in histories if not h.bottomed] or list(histories)
    best = min(feasible, key=lambda h: h.peak_ground_force_W)
    error = 0.0
    for history in histories:
        trajectory = replay(config, history.commands, len(history.commands) * config.time_step)
        error = max(error, abs(trajectory.metrics["peak_ground_force_W"] - history.peak_ground_force_W))
        if history is best:
            compression = _first_compression(trajectory)
    return best, compression, error


def _problem(config, compression: float, num_knots: int) -> DropProblem:
    return DropProblem(config, knot_times(SPAN_FACTOR * compression, num_knots), WINDOW_FACTOR * compression)


def _unit(config, commands: np.ndarray) -> np.ndarray:
    low, high = config.strut.orifice_area_min, config.strut.orifice_area_max
    return (commands - low) / (high - low)


def optimize_drop(config, histories, num_knots: int = DEFAULT_KNOTS) -> dict:
    """One drop's record (see :mod:`baselines.optimum.data` for the keys)."""
    best, compression, error = _warm_start(config, histories)
    problem = _problem(config, compression, num_knots)
    solution = solve(problem, fit_knots(problem.basis, _unit(config, best.commands)))
    if solution.bottomed or not solution.success:
        # SLSQP stalled (a line search that found no descent) or ended bottoming: restart from the passive
        # orifice, then from the smallest (the stiffest strut, which the stroke limit cannot be short of), and
        # keep the lowest schedule that does not bottom.
        passive = next((h for h in histories if h.controller == "passive"), best)
        for start in (_unit(config, passive.commands[0]), 0.0):
            retry = solve(_problem(config, compression, num_knots), np.full(num_knots, start))
            if not retry.bottomed and (solution.bottomed or retry.peak_ground_force_W < solution.peak_ground_force_W):
                solution = retry
    candidates = [(h.peak_ground_force_W, f"replay:{h.controller}") for h in histories if not h.bottomed]
    if not solution.bottomed:
        candidates.append((solution.peak_ground_force_W, "schedule"))
    if not candidates:
        # The optimum is over schedules that do not bottom: none found is no optimum, not a bottomed one.
        raise RuntimeError(
            f"no command schedule that does not bottom was found on the drop at {config.drop.sink_rate:.4g} m/s, "
            f"{config.drop.sprung_mass:.5g} kg: every controller and every SLSQP start bottomed"
        )
    optimum, source = min(candidates)
    record = {
        "optimum_W": optimum,
        "source": source,
        "best_controller": best.controller,
        "best_controller_peak_W": best.peak_ground_force_W,
        "controllers": {h.controller: {"peak_W": h.peak_ground_force_W, "bottomed": h.bottomed} for h in histories},
        "replay_error_W": error,
        "flat_force_bound_W": flat_force_bound(config) / config.drop.weight,
        "schedule": {
            "peak_W": solution.peak_ground_force_W,
            "bottomed": solution.bottomed,
            "max_stroke": solution.max_stroke,
            "knot_times": solution.times.tolist(),
            "knot_values": solution.values.tolist(),
            "iterations": solution.iterations,
            "simulated": solution.simulated,
            "success": solution.success,
            "message": solution.message,
            "window": solution.window,
            "compression_end": solution.compression_end,
            "compression_in_window": solution.compression_end < solution.window,
        },
    }
    if source.startswith("replay:"):
        # The knots did not beat a controller: ship its history, the schedule that reaches the optimum.
        record["commands"] = next(h for h in histories if f"replay:{h.controller}" == source).commands.tolist()
    return record


def optimize_suite(
    name: str,
    num_drops: int,
    num_knots: int = DEFAULT_KNOTS,
    workers: int = 1,
    progress=print,
    partial_record: dict | None = None,
    on_drop=None,
) -> tuple[dict, tuple]:
    """``(record, (configs, histories))`` of the first ``num_drops`` drops of suite ``name``; the drops solved
    by ``workers`` processes (each drop's figures do not depend on how many).

    ``partial_record``, an unfinished record of the same suite and knots, resumes it: its drops are kept.
    ``on_drop(record)`` is called with the unfinished record (``"complete": False``) after every drop.
    """
    start = time.perf_counter()
    suite = suite_named(name)
    configs, histories = controller_histories(suite, num_drops)
    drops = list(partial_record["drops"]) if partial_record else []
    earlier = partial_record["wall_s"] if partial_record else 0.0

    def record(complete: bool) -> dict:
        return {
            "env_id": suite.env_spec("DropTest").id,
            "num_drops": len(drops),
            "knots": num_knots,
            "optima_W": [d["optimum_W"] for d in drops],
            "drops": drops,
            "complete": complete,
            "wall_s": earlier + time.perf_counter() - start,
        }

    todo = range(len(drops), num_drops)
    with ProcessPoolExecutor(workers) if workers > 1 else _Serial() as pool:
        solve_drop = partial(optimize_drop, num_knots=num_knots)
        solved = pool.map(solve_drop, [configs[i] for i in todo], [histories[i] for i in todo])
        for i, drop in zip(todo, solved, strict=True):
            drops.append(drop)
            progress(_row(name, i, drop))
            if on_drop is not None:
                on_drop(record(complete=False))
    return record(complete=True), (configs, histories)


class _Serial:
    """In-process stand-in for an executor."""

    map = staticmethod(map)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _row(suite: str, drop: int, record: dict) -> str:
    best = record["best_controller_peak_W"]
    gain = 100.0 * (best - record["optimum_W"]) / best
    return (
        f"{suite:26s} {drop:4d}  {record['best_controller']:15s} {best:7.4f}  {record['optimum_W']:7.4f}  "
        f"{gain:6.2f} %  {record['source']}"
    )


def convergence(name: str, record: dict, configs, histories, drops=None) -> list[dict]:
    """Per check drop of suite ``name``: the optimum from the production start and knots (``record``), from the
    passive controller's constant command, and with the knot spacing halved; their relative differences."""
    figures = []
    for i in CHECK_DROPS.get(name, ()) if drops is None else drops:
        config, drop_histories, knots = configs[i], histories[i], record["knots"]
        best, compression, _ = _warm_start(config, drop_histories)
        production = record["drops"][i]["schedule"]["peak_W"]  # the shipped schedule's optimum
        passive = next(h for h in drop_histories if h.controller == "passive")
        problem = _problem(config, compression, knots)
        other = solve(problem, np.full(knots, _unit(config, passive.commands[0])))
        fine_problem = _problem(config, compression, 2 * knots - 1)
        fine = solve(fine_problem, fit_knots(fine_problem.basis, _unit(config, best.commands)))
        figures.append(
            {
                "suite": name,
                "drop": i,
                "knots": knots,
                "optimum_W": production,
                "passive_start_W": other.peak_ground_force_W,
                "passive_start_iterations": other.iterations,
                "halved_spacing_W": fine.peak_ground_force_W,
                "halved_spacing_knots": 2 * knots - 1,
                "starts_difference": abs(other.peak_ground_force_W - production) / production,
                "spacing_difference": abs(fine.peak_ground_force_W - production) / production,
                "bottomed": other.bottomed or fine.bottomed,
            }
        )
    return figures
