"""Aggregate scores over runs and tasks: the interquartile mean and its stratified bootstrap interval.

The method of Agarwal et al., "Deep Reinforcement Learning at the Edge of the Statistical Precipice"
(NeurIPS 2021), as rliable implements it: the statistic is the interquartile mean (IQM) of every
``(run, task)`` score, and its confidence interval comes from a *stratified* bootstrap that resamples the
runs with replacement independently within each task (rliable's ``StratifiedBootstrap``), so every task
keeps its weight in each resample.

Here a run is one training seed of an agent and a task one drop of a benchmark suite.
"""

import math

import numpy as np
from scipy import stats

from gear_env.envs.checks import check_count

__all__ = ["DEFAULT_RESAMPLES", "iqm", "iqm_interval"]

#: Bootstrap resamples of :func:`iqm_interval` (rliable's examples use 2,000 for the IQM's interval).
DEFAULT_RESAMPLES = 2000


def iqm(values) -> float:
    """The interquartile mean of every entry of ``values``: the mean of the middle 50 %.

    ``scipy.stats.trim_mean(values, 0.25)`` over the flattened array, which cuts ``floor(0.25·n)`` entries from
    each end (``iqm([1, ..., 8])`` is the mean of 3, 4, 5, 6: 4.5).

    Raises:
        ValueError: ``values`` is empty or not finite.
    """
    flat = np.asarray(values, dtype=float).ravel()
    if flat.size == 0 or not np.all(np.isfinite(flat)):
        raise ValueError(f"values must be a non-empty array of finite numbers, got {values!r}")
    return float(stats.trim_mean(flat, 0.25))


def _iqm_of_tasks(*tasks, axis=-1):
    """The IQM over every run of every task, each task one sample of :func:`scipy.stats.bootstrap` (vectorized)."""
    return stats.trim_mean(np.concatenate(tasks, axis=axis), 0.25, axis=axis)


def iqm_interval(
    scores, confidence: float = 0.95, n_resamples: int = DEFAULT_RESAMPLES, seed: int = 0
) -> tuple[float, float, float]:
    """The IQM of ``scores`` and its stratified-bootstrap confidence interval: ``(iqm, low, high)``.

    Args:
        scores: a ``(num_runs, num_tasks)`` array (one row per run, e.g. a training seed; one column per task,
            e.g. a drop); a 1-D array is one task.
        confidence: the interval's confidence level, in (0, 1).
        n_resamples: bootstrap resamples.
        seed: the resampling generator's seed (the same scores and seed give the same interval).

    Each task's column is one sample of :func:`scipy.stats.bootstrap` with ``paired=False``, so the runs are
    resampled with replacement independently within each task, and the statistic is the IQM of all entries of
    the resample: Agarwal et al.'s stratified bootstrap.  The interval is the **percentile** interval (rliable's
    default).  With a single run there is nothing to resample within a task and nothing measured about the
    spread between runs: the function returns ``(iqm, nan, nan)``, no interval, rather than the zero-width one
    a bootstrap would give.

    Raises:
        ValueError: ``scores`` is not a non-empty finite 1-D or 2-D array, or ``confidence`` / ``n_resamples``
            are out of range.
    """
    array = np.asarray(scores, dtype=float)
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2 or array.size == 0 or not np.all(np.isfinite(array)):
        raise ValueError(f"scores must be a non-empty finite (num_runs, num_tasks) array, got shape {array.shape}")
    if isinstance(confidence, bool) or not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    check_count("n_resamples", n_resamples)
    center = iqm(array)
    if array.shape[0] == 1:
        return center, math.nan, math.nan
    result = stats.bootstrap(
        tuple(array.T),
        _iqm_of_tasks,
        n_resamples=int(n_resamples),
        paired=False,
        vectorized=True,
        confidence_level=confidence,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return center, float(result.confidence_interval.low), float(result.confidence_interval.high)
