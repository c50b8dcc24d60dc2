"""The docs' tables of the per-drop optima, from ``optima.json`` (``python -m baselines.optimum --report DIR``).

Two tables: per suite the best controller, the optimum, the gain over the controller, the flat-force bound and
the optimum over the bound; and the convergence check.  A Monte-Carlo suite's means are all over one subset,
the drops where some controller did not bottom (on the others no controller is a fair comparison), and the
caption says how many those are.
"""

from pathlib import Path

import numpy as np

_RESULTS_HEADER = (
    "| suite | drops | best controller (peak W) | optimum (W) | gain over the best controller "
    "| flat-force bound (W) | optimum / bound |\n| --- | --- | --- | --- | --- | --- | --- |"
)
_CONVERGENCE_HEADER = (
    "| suite | drop | optimum, {knots} knots | passive start | difference | {fine} knots | difference "
    "| score points |\n"
    "| --- | --- | --- | --- | --- | --- | --- | --- |"
)


def _compared(drops: list) -> list:
    """The drops of a Monte-Carlo suite where some controller did not bottom."""
    return [d for d in drops if not all(c["bottomed"] for c in d["controllers"].values())]


def _suite_row(name: str, record: dict) -> tuple[str, int]:
    """The results row of one suite and how many of its drops every controller bottomed."""
    if not record.get("complete", True):
        raise ValueError(f"suite {name!r} is an unfinished run ({record['num_drops']} drops): finish it first")
    drops = record["drops"]
    compared = _compared(drops) if len(drops) > 1 else drops  # a single drop is its suite's figure either way
    if not compared:
        raise ValueError(f"no drop of {name!r} where some controller did not bottom")
    best = np.array([d["best_controller_peak_W"] for d in compared])
    optimum = np.array([d["optimum_W"] for d in compared])
    bound = np.array([d["flat_force_bound_W"] for d in compared])
    gain = 100.0 * (best - optimum) / best
    if len(drops) == 1:
        (drop,) = drops
        controller = f"`{drop['best_controller']}` {best[0]:.4f}"
        figures = f"{optimum[0]:.4f} | {gain[0]:.2f} % | {bound[0]:.4f} | {optimum[0] / bound[0]:.3f}"
    else:
        names, counts = np.unique([d["best_controller"] for d in compared], return_counts=True)
        order = np.argsort(-counts, kind="stable")
        wins = ", ".join(f"`{names[k]}` {counts[k]}" for k in order)
        controller = f"mean {best.mean():.4f} (best: {wins})"
        figures = (
            f"mean {optimum.mean():.4f} | mean {gain.mean():.2f} % (from {gain.min():.2f} to {gain.max():.2f} %) "
            f"| mean {bound.mean():.4f} | mean {(optimum / bound).mean():.3f}"
        )
    drop_count = f"{len(drops)}" if len(compared) == len(drops) else f"{len(compared)} of {len(drops)}"
    return f"| `{name}` | {drop_count} | {controller} | {figures} |", len(drops) - len(compared)


def results_table(data: dict) -> str:
    """The per-suite table of ``data`` (the contents of ``optima.json``), with its caption."""
    rows, excluded = [], []
    for name, record in data["suites"].items():
        row, bottomed = _suite_row(name, record)
        rows.append(row)
        if bottomed:
            excluded.append(f"{bottomed} of `{name}`")
    caption = (
        "A Monte-Carlo suite's figures are means over its drops where some controller did not bottom (every "
        "controller bottomed on " + ", ".join(excluded) + "); the gain is over the best controller that did not."
        if excluded
        else "No drop bottomed every controller."
    )
    drops = [d for record in data["suites"].values() for d in record["drops"]]
    schedule = sum(d["source"] == "schedule" for d in drops)
    solved = sum(d["schedule"]["success"] for d in drops)
    inside = sum(d["schedule"]["compression_in_window"] for d in drops)
    checks = (
        f"Of the {len(drops)} optima, {schedule} come from the optimized schedule and {len(drops) - schedule} from "
        f"a controller's replay; SLSQP reported convergence on {solved}; the first compression ended inside the "
        f"window on {inside}; the largest difference between a controller's replay and the env's peak is "
        f"{max(d['replay_error_W'] for d in drops):.1e} W."
    )
    return "\n".join([_RESULTS_HEADER, *rows]) + "\n\n" + caption + " " + checks + "\n"


def convergence_table(data: dict) -> str:
    """The convergence check's table of ``data`` and its largest differences."""
    checks = data.get("convergence") or []
    if not checks:
        raise ValueError("the data file holds no convergence check (python -m baselines.optimum --check)")
    knots = {c["knots"] for c in checks}
    fine = {c["halved_spacing_knots"] for c in checks}
    if len(knots) != 1 or len(fine) != 1:
        raise ValueError(f"the convergence checks mix knot counts: {sorted(knots)} and {sorted(fine)}")
    points = [_score_points(data, c) for c in checks]
    rows = [
        f"| `{c['suite']}` | {c['drop']} | {c['optimum_W']:.5f} W | {c['passive_start_W']:.5f} W "
        f"| {100 * c['starts_difference']:.3f} % | {c['halved_spacing_W']:.5f} W "
        f"| {100 * c['spacing_difference']:.3f} % | {p:.2f} |"
        for c, p in zip(checks, points, strict=True)
    ]
    largest = (
        f"The largest differences: {100 * max(c['starts_difference'] for c in checks):.3f} % between the starts, "
        f"{100 * max(c['spacing_difference'] for c in checks):.3f} % from halving the spacing. Score points: "
        f"what the halving moves a normalized score by, `100·(optimum − finer)/(passive − finer)` with the drop's "
        f"passive peak (largest {max(points):.2f}): the finer knots are lower on every drop, so the shipped "
        "optimum is above the schedules' limit by at least that much, and a score near 100 reads that much high."
    )
    header = _CONVERGENCE_HEADER.format(knots=knots.pop(), fine=fine.pop())
    return "\n".join([header, *rows]) + "\n\n" + largest + "\n"


def _score_points(data: dict, check: dict) -> float:
    """What the check's halved knot spacing moves a normalized score by: ``100·(optimum − finer)/(passive −
    finer)``, with the passive peak of the check's drop."""
    drop = data["suites"][check["suite"]]["drops"][check["drop"]]
    passive = drop["controllers"]["passive"]["peak_W"]
    finer = check["halved_spacing_W"]
    return 100.0 * (check["optimum_W"] - finer) / (passive - finer)


#: The files ``--report DIR`` writes, and what each holds.
REPORTS = {"optimum.md": results_table, "optimum_convergence.md": convergence_table}


def write_reports(data: dict, directory, source: str) -> list:
    """Write :data:`REPORTS` of ``data``, read from the file named ``source``, into ``directory``; returns their
    paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    header = (
        f"Generated from `{source}` by `python -m baselines.optimum --report DIR` (each suite's record there keeps "
        "the command that made it).\n\n"
    )
    tables = {name: table(data) for name, table in REPORTS.items()}  # every table made before any is written
    paths = []
    for name, table in tables.items():
        path = directory / name
        path.write_text(header + table)
        paths.append(path)
    return paths
