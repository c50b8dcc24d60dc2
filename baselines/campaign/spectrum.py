"""The load spectrum of a campaign's landings: the exceedance curve and the loads exceeded once per 10³ … 10⁶.

Sort the ``N`` peak loads from the largest down, ``x₁ ≥ x₂ ≥ … ≥ x_N``: ``k`` landings equal or exceed
``x_k``, so ``x_k`` is exceeded once per ``N/k`` landings.  :func:`exceedance_curve` gives these pairs
``[x_k, N/k]`` on a logarithmic grid of ``k`` (``k = 1``: the largest load, once per ``N`` landings).

The load exceeded once per ``1/q`` landings (:func:`exceedance_quantile`) is the order statistic
``x_k`` with ``k = round(N·q)``, with a 95 % **exact order-statistic bootstrap** interval: the
percentile interval of the bootstrap distribution of ``x_k``, computed in closed form rather than by
resampling.  In a resample of the ``N`` loads, the count of values at or above ``x_j`` is
``Binomial(N, j/N)``, so the resample's ``k``-th largest ``Q*`` satisfies
``P(Q* ≥ x_j) = P(Binomial(N, j/N) ≥ k)``; the interval is the 2.5 % and 97.5 % points of that
distribution over ``x₁, x₂, …`` (what ``scipy.stats.bootstrap`` with the percentile method converges
to with infinitely many resamples, at no resampling cost for 10⁶ loads).

A level is reported only when the campaign expects at least :data:`MIN_EXCEEDANCES` landings beyond it
(``N·q ≥ 10``, **chosen**): the bootstrap of the few largest values of a sample cannot see beyond its
maximum (for ``k = 1`` the interval's top is the sample's largest load), so a level with fewer
exceedances is ``null`` in the report, not a figure.
"""

import math

import numpy as np

__all__ = ["LEVELS", "MIN_EXCEEDANCES", "exceedance_curve", "exceedance_quantile", "quantiles"]

#: The exceedance rates reported: once per 10³, 10⁴, 10⁵ and 10⁶ landings (the keys of ``spectrum.json``); 10³
#: is all that a campaign of 10⁴ landings up to (not including) 10⁵ can estimate (NACA Report 1214 quotes its
#: sink rates at it too).
LEVELS = {"1e-3": 1e-3, "1e-4": 1e-4, "1e-5": 1e-5, "1e-6": 1e-6}

#: Fewest expected exceedances ``N·q`` for a level to be estimated (chosen; see the module).
MIN_EXCEEDANCES = 10

#: The bootstrap interval's confidence.
CONFIDENCE = 0.95


def _descending(loads) -> np.ndarray:
    loads = np.asarray(loads, dtype=np.float64).ravel()
    if loads.size == 0:
        raise ValueError("loads must not be empty")
    if not np.isfinite(loads).all():
        raise ValueError("loads must be finite")
    return np.sort(loads)[::-1]


def exceedance_curve(loads, points: int = 300) -> list[list[float]]:
    """``[[load, landings per exceedance], ...]`` from the largest load (once per ``N``) to the smallest (once
    per landing), at about ``points`` ranks ``k`` spaced evenly in ``log k`` (every rank when ``N`` is smaller).
    """
    x = _descending(loads)
    n = x.size
    ranks = np.unique(np.rint(np.logspace(0.0, math.log10(n), max(int(points), 2))).astype(np.int64))
    ranks = np.unique(np.concatenate([[1, n], ranks[(ranks >= 1) & (ranks <= n)]]))
    return [[float(x[k - 1]), n / float(k)] for k in ranks]


def exceedance_quantile(loads, rate: float, min_exceedances: int = MIN_EXCEEDANCES, confidence: float = CONFIDENCE):
    """``{"value", "low", "high"}``: the load exceeded once per ``1/rate`` landings and its bootstrap interval.

    All three are ``None`` when fewer than ``min_exceedances`` landings are expected beyond it
    (``len(loads)·rate < min_exceedances``).
    """
    if not 0.0 < rate < 1.0:
        raise ValueError(f"rate must be in (0, 1), got {rate!r}")
    x = _descending(loads)
    n = x.size
    if n * rate < min_exceedances or n * rate < 1.0:
        return {"value": None, "low": None, "high": None}
    from scipy.stats import binom

    k = max(1, int(round(n * rate)))
    last = min(n, int(k + 10.0 * math.sqrt(k) + 30))
    j = np.arange(0, last + 1)
    # at_least[j] = P(Q* >= x_j) = P(Binomial(n, j/n) >= k), at_least[0] = 0.
    at_least = binom.sf(k - 1, n, j / n)
    tail = (1.0 - confidence) / 2.0
    # P(Q* <= x_j) = 1 - at_least[j - 1]: the lower point is the largest j with at_least[j - 1] <= 1 - tail,
    # the upper one the largest j with at_least[j - 1] <= tail.
    low_j = int(np.flatnonzero(at_least[:-1] <= 1.0 - tail)[-1]) + 1
    high_j = int(np.flatnonzero(at_least[:-1] <= tail)[-1]) + 1
    return {"value": float(x[k - 1]), "low": float(x[low_j - 1]), "high": float(x[high_j - 1])}


def quantiles(loads, levels: dict | None = None, min_exceedances: int = MIN_EXCEEDANCES) -> dict:
    """:func:`exceedance_quantile` at every level of ``levels`` (default :data:`LEVELS`), by the level's key."""
    levels = LEVELS if levels is None else levels
    x = _descending(loads)
    return {key: exceedance_quantile(x, rate, min_exceedances) for key, rate in levels.items()}
