"""The shipped per-drop optima of the DropTest suites (``optima.json``) and the normalized score.

``optima.json`` holds, per suite (``suites[name]``): ``env_id``, ``num_drops``, ``knots``, ``optima_W`` (the
per-drop optimum, peak ground force in weights ``W``) and ``drops``, one record per drop: ``optimum_W``, ``source``
(``"schedule"``, the optimized knots, or ``"replay:<controller>"`` when a controller's exact history was lower),
``best_controller`` and ``best_controller_peak_W``, ``controllers`` (every controller's peak and bottoming on that
drop), ``replay_error_W`` (largest difference between a controller's replay on the simulator and the env's figure),
``flat_force_bound_W`` and ``schedule`` (knot times and values in ``[0, 1]``, its replay's peak, stroke and
bottoming, SLSQP's iterations, success and message, the window, the first compression's end); ``complete`` is false
while a run has not finished the suite. The top level records the ``command`` that made it, ``version``, ``commit``,
``wall_s`` and ``convergence`` (:func:`baselines.optimum.generate.convergence`).
"""

import functools
import json
from pathlib import Path

import numpy as np

__all__ = ["DATA_FILE", "SUBSET_SIZE", "load", "normalized_scores", "optima"]

#: Drops of a Monte-Carlo suite that have an optimum: its first 64, the drops of its quick version.
SUBSET_SIZE = 64

DATA_FILE = Path(__file__).with_name("optima.json")


@functools.cache
def load(path: Path = DATA_FILE) -> dict:
    """The data file's contents (cached; do not modify)."""
    return json.loads(Path(path).read_text())


def optima(suite_name: str) -> np.ndarray | None:
    """The per-drop optimum peak ground force (W) of drops ``0..n-1`` of suite ``suite_name`` (``n`` = 1 for a
    single drop, :data:`SUBSET_SIZE` for a Monte-Carlo suite); ``None`` if the file has none for it."""
    # Imported here: the benchmark reads these scores, so this module must not import it at load.
    from baselines.optimum.histories import suite_named

    suite_named(suite_name)
    record = load()["suites"].get(suite_name)
    if record is None:
        return None
    if not record.get("complete", True):
        raise ValueError(f"{DATA_FILE.name} holds an unfinished run of {suite_name!r} (python -m baselines.optimum)")
    return np.array(record["optima_W"], dtype=float)


def normalized_scores(suite_name: str, peaks_W, zero_peaks_W) -> np.ndarray:
    """Per drop ``100·(zero − peak)/(zero − optimum)`` over the first drops that have optima.

    ``peaks_W`` are a controller's peak ground forces (W) on the suite's first drops, ``zero_peaks_W`` those of
    the benchmark's ``passive`` on the same drops (the fixed orifice best on the suite's design drop: the nominal
    drop for a Monte-Carlo suite, the laboratory drop for an in-service one): passive scores 0, the optimum
    100.  A drop where the zero is not above the optimum has no score and raises.  The scores cover the first
    ``min(len(peaks_W), len(optima))`` drops: longer inputs are scored over the drops that have optima, and a run
    of fewer drops than the subset (a smaller Monte-Carlo suite) on the drops it ran, which ``zero_peaks_W`` must
    cover too.
    """
    best = optima(suite_name)
    if best is None:
        raise ValueError(f"suite_name {suite_name!r} has no optima in {DATA_FILE.name}")
    return scores_between(peaks_W, zero_peaks_W, best, suite_name)


def scores_between(peaks_W, zero_peaks_W, optima_W, suite_name: str) -> np.ndarray:
    """:func:`normalized_scores` against the given per-drop ``optima_W`` (the file's, or a test's stand-in), with
    its checks; ``suite_name`` names the suite in the errors."""
    best = np.asarray(optima_W, dtype=float)
    peaks, zero = (np.asarray(values, dtype=float) for values in (peaks_W, zero_peaks_W))
    for field, values in (("peaks_W", peaks), ("zero_peaks_W", zero)):
        if values.ndim != 1 or len(values) == 0:
            raise ValueError(f"{field} must be a non-empty 1-D array of drops of {suite_name!r}, got {values.shape}")
    n = min(len(best), len(peaks))
    if len(zero) < n:
        raise ValueError(f"zero_peaks_W must hold the {n} scored drops of {suite_name!r}, got {len(zero)}")
    # A NaN or infinite peak would score NaN or -inf and surface later, in the statistics, without its drop.
    for field, values in (("peaks_W", peaks[:n]), ("zero_peaks_W", zero[:n])):
        if not np.all(np.isfinite(values)):
            drop = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ValueError(f"{field}[{drop}] = {float(values[drop])!r} W of {suite_name!r} is not finite")
    span = zero[:n] - best[:n]
    if not np.all(span > 0.0):
        drop = int(np.flatnonzero(~(span > 0.0))[0])
        raise ValueError(
            f"zero_peaks_W[{drop}] = {float(zero[drop])!r} W is not above the optimum {float(best[drop])!r} W "
            f"of {suite_name!r}"
        )
    return 100.0 * (zero[:n] - peaks[:n]) / span
