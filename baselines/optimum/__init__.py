"""The per-drop optimum of the DropTest benchmark: the lowest peak ground force any controller could reach.

For each drop of the nominal and FAR 25 suites (v0 and v1) and the first :data:`SUBSET_SIZE` drops of each
Monte-Carlo suite, a clairvoyant, noise-free command schedule optimized on the package's simulator (through
the valve's lag and rate limit, within the orifice's limits, without bottoming), warm-started from the best
controller's own history (:mod:`baselines.optimum.generate`). The results ship in ``optima.json``:
:func:`optima` reads them, :func:`normalized_scores` scores a controller between the benchmark's ``passive``
(0: the fixed orifice best on the suite's design drop) and the optimum (100). ``python -m baselines.optimum``
regenerates the file; see docs/benchmark/optimum.md.
"""

from baselines.optimum.data import SUBSET_SIZE, normalized_scores, optima, scores_between

__all__ = ["SUBSET_SIZE", "normalized_scores", "optima", "scores_between"]
