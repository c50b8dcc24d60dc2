"""The DropTest benchmark: its suites (:data:`SUITES`), summary, leaderboard columns and plots (:data:`BENCH`).

Three measuring sticks of a drop's peak ground force: ``ideal_ratio`` over the loose floor
:func:`gear_env.metrics.ideal_peak_force`, ``bound_ratio`` over the tight flat-force bound
:func:`gear_env.metrics.flat_force_bound` (MODEL.md section 3; neither is reachable), and the **normalized
score** (:func:`add_scores`): 0 for the ``passive`` row of the same suite (the fixed orifice best on the suite's
design drop), 100 for the
drop's optimum over open-loop command schedules (:mod:`baselines.optimum`), on the drops of a suite that have
optima (every drop of the nominal and FAR 25 suites, the first 64 of a Monte-Carlo suite).
"""

import math
from pathlib import Path

import numpy as np

from baselines import drop_test as _controllers  # noqa: F401  (registers the DropTest controllers)
from baselines.benchmark.runner import EnvBench, Suite
from baselines.stats import iqm_interval
from baselines.targets import contest_targets, drop_targets
from gear_env import presets

ENV = "DropTest"

#: The Monte-Carlo spread: sink rate 8–12 ft/s, sprung mass ±15 %, lift 0 to the weight, seal
#: friction 0.05–0.15, gas preload ±10 %.
MONTE_CARLO_RANGES = {
    "sink_rate_range": (2.4384, 3.6576),
    "sprung_mass_scale_range": (0.85, 1.15),
    "lift_ratio_range": (0.0, 1.0),
    "friction_coefficient_range": (0.05, 0.15),
    "extended_pressure_scale_range": (0.9, 1.1),
}

#: The in-service spread, beside :data:`MONTE_CARLO_RANGES` (MODEL.md 8.3–8.5): the day from −40 °C to +50 °C,
#: 0–5 % of the gas volume's oil missing, the valve lag 1.5–4 ms, and a touchdown speed of 55–75 m/s (chosen:
#: about an F-15's approach speed).
IN_SERVICE_RANGES = {
    "ambient_temperature_range": (233.15, 323.15),
    "oil_deficit_fraction_range": (0.0, 0.05),
    "valve_time_constant_range": (0.0015, 0.004),
    "horizontal_speed_range": (55.0, 75.0),
}

IN_SERVICE_ID = "gear_env/DropTest-v1"

SUITES = [
    Suite("nominal", presets.F15_DROP_TEST, description="the paper's drop: 10 ft/s, no lift"),
    Suite("far25_limit", presets.FAR25_LIMIT_DROP, description="FAR 25.473 limit drop: 10 ft/s, lift = weight"),
    Suite("far25_reserve", presets.FAR25_RESERVE_DROP, description="FAR 25.723 reserve drop: 12 ft/s, lift = weight"),
    Suite(
        "monte_carlo",
        presets.F15_DROP_TEST,
        num_envs=1000,
        quick_num_envs=64,
        ranges=MONTE_CARLO_RANGES,
        seed=2024,
        description="1,000 drops around the nominal: sink 8-12 ft/s, mass ±15 %, lift 0-1, friction 0.05-0.15, "
        "preload ±10 %",
    ),
    # In service (DropTest-v1, sensors on): the same drops on the aircraft, the controllers designed as above,
    # on the laboratory drop of the v0 suite of the same name.
    Suite(
        "in_service_nominal",
        presets.F15_IN_SERVICE_DROP,
        env_id=IN_SERVICE_ID,
        design_config=presets.F15_DROP_TEST,
        description="the paper's drop on the aircraft: 60 m/s, 15 °C, every in-service effect, noisy late sensors",
    ),
    Suite(
        "in_service_far25_limit",
        presets.IN_SERVICE_FAR25_LIMIT_DROP,
        env_id=IN_SERVICE_ID,
        design_config=presets.FAR25_LIMIT_DROP,
        description="FAR 25.473 limit drop in service: 10 ft/s, lift = weight, 60 m/s",
    ),
    Suite(
        "in_service_far25_reserve",
        presets.IN_SERVICE_FAR25_RESERVE_DROP,
        env_id=IN_SERVICE_ID,
        design_config=presets.FAR25_RESERVE_DROP,
        description="FAR 25.723 reserve drop in service: 12 ft/s, lift = weight, 60 m/s",
    ),
    Suite(
        "in_service_monte_carlo",
        presets.F15_IN_SERVICE_DROP,
        num_envs=1000,
        quick_num_envs=64,
        ranges={**MONTE_CARLO_RANGES, **IN_SERVICE_RANGES},
        seed=2024,
        env_id=IN_SERVICE_ID,
        design_config=presets.F15_DROP_TEST,
        description="1,000 drops on the aircraft: the Monte-Carlo spread and -40 to +50 °C, 0-5 % oil missing, "
        "valve lag 1.5-4 ms, 55-75 m/s; sensors on",
    ),
]

#: An in-service suite and the v0 suite its growth is measured against.
V0_SUITE = {s.name: s.name.removeprefix("in_service_") for s in SUITES if s.env_id == IN_SERVICE_ID}

#: Columns of the leaderboard: ``(row key, header, format)``.
TABLE = (
    ("suite", "suite", "{}"),
    ("controller", "controller", "{}"),
    ("mean_peak_ground_force_W", "peak Fg/W", "{:.3f}"),
    ("mean_ideal_ratio", "peak/ideal", "{:.3f}"),
    ("mean_bound_ratio", "peak/bound", "{:.3f}"),
    ("mean_normalized_score", "score", "{:.1f}"),
    ("iqm_normalized_score", "IQM score", "{:.1f}"),
    ("mean_efficiency", "efficiency", "{:.3f}"),
    ("bottoming_rate", "bottomed", "{:.1%}"),
    ("bounce_rate", "bounced", "{:.1%}"),
    ("mean_max_stroke", "max stroke (m)", "{:.4f}"),
    ("mean_peak_drag_force_W", "peak drag/W", "{:.3f}"),
    ("mean_spin_up_time", "spin-up (s)", "{:.4f}"),
    ("peak_growth_over_v0", "peak vs v0", "{:+.1%}"),
    ("num_drops", "drops", "{}"),
)


def make_env(suite: Suite, num_envs: int):
    """The suite's vector env of ``num_envs`` drops, reporting metrics."""
    return suite.env_spec(ENV).vector_class(num_envs, suite.config, record_metrics=True, **suite.ranges)


def calibration(suite: Suite) -> dict:
    """The controllers' calibration: the env's observation scales over the suite's sink-rate range."""
    scales = suite.env_spec(ENV).observation_scales(suite.config, sink_rate_range=suite.ranges.get("sink_rate_range"))
    return {"scales": scales}


def summarize(metrics: list[dict], suite: Suite | None = None) -> dict:
    """One leaderboard row's figures from the drops' metrics."""

    def column(key):
        return np.array([m[key] for m in metrics], dtype=float)

    peak = column("peak_ground_force_W")
    settling = column("settling_time")
    return {
        "num_drops": len(metrics),
        "mean_peak_ground_force_W": float(peak.mean()),
        "p95_peak_ground_force_W": float(np.percentile(peak, 95)),
        "max_peak_ground_force_W": float(peak.max()),
        "mean_ideal_ratio": float(column("ideal_ratio").mean()),
        "mean_bound_ratio": float(column("bound_ratio").mean()),
        "mean_peak_strut_force_W": float(column("peak_strut_force_W").mean()),
        "mean_efficiency": float(column("efficiency").mean()),
        "bottoming_rate": float(column("bottomed").mean()),
        "bounce_rate": float(column("bounced").mean()),
        "mean_max_stroke": float(column("max_stroke").mean()),
        "mean_settling_time": float(np.nanmean(settling)) if np.isfinite(settling).any() else math.nan,
        **_in_service_summary(metrics),
    }


def _in_service_summary(metrics: list[dict]) -> dict:
    """The in-service figures of a row (none for the laboratory drop's rows)."""
    if not metrics or "peak_drag_force" not in metrics[0]:
        return {}
    spin_up = np.array([m["spin_up_time"] for m in metrics], dtype=float)
    return {
        "mean_peak_drag_force": float(np.mean([m["peak_drag_force"] for m in metrics])),
        "mean_peak_drag_force_W": float(np.mean([m["peak_drag_force_W"] for m in metrics])),
        "mean_spin_up_time": float(np.nanmean(spin_up)) if np.isfinite(spin_up).any() else math.nan,
        "mean_effective_exponent": float(np.nanmean([m["effective_exponent"] for m in metrics])),
    }


def growth_over_v0(rows: list[dict]) -> None:
    """Add ``peak_growth_over_v0`` to each in-service row: how much the controller's mean peak ground force grew
    from its v0 suite (``in_service_nominal`` over ``nominal``, ...), where both rows were run."""
    by_key = {(r["suite"], r["controller"]): r for r in rows if r["env"] == ENV}
    for (suite, controller), row in by_key.items():
        v0 = by_key.get((V0_SUITE.get(suite), controller))
        if v0 is not None:
            row["peak_growth_over_v0"] = row["mean_peak_ground_force_W"] / v0["mean_peak_ground_force_W"] - 1.0


def suite_optima(suite_name: str) -> np.ndarray | None:
    """The per-drop optimum peak ground force (W) of the suite's first drops (:func:`baselines.optimum.optima`);
    ``None`` where the suite has none (a suite not of :data:`SUITES` has none), or where that module or its
    recorded optima are not there."""
    if suite_name not in {s.name for s in SUITES}:
        return None
    try:
        from baselines.optimum import optima  # imports this module: loaded only when scoring
    except ImportError:
        return None
    try:
        return optima(suite_name)
    except FileNotFoundError:
        return None


def scored_size(suite: Suite) -> int:
    """How many of the suite's first drops have optima (0: none), the drops a controller's seeds run on."""
    found = suite_optima(suite.name)
    return 0 if found is None else len(found)


def _peaks(metrics: list[dict], count: int) -> np.ndarray:
    return np.array([m["peak_ground_force_W"] for m in metrics[:count]], dtype=float)


def add_scores(rows: list[dict], results: dict) -> None:
    """Add the normalized scores to every row of a suite with optima (:func:`suite_optima`), where ``passive``
    ran on it.

    Per drop ``100·(zero − peak)/(zero − optimum)`` (:func:`baselines.optimum.normalized_scores`), ``zero`` the
    ``passive`` row's peak on the same drop, over the first ``n`` drops that have optima (fewer if the suite ran
    fewer).  A row gains ``mean_normalized_score``, ``iqm_normalized_score`` (:func:`baselines.stats.iqm`),
    ``per_drop_optimum_W`` (the mean optimum over the scored drops), ``num_scored_drops`` and ``num_seeds``.
    A controller with ``seed_factories`` has its seeds' runs in ``results[...]["seed_metrics"]``: its score
    columns are over every seed's drops, with ``iqm_ci_low``/``iqm_ci_high`` (the 95 % stratified bootstrap
    interval of the IQM, :func:`baselines.stats.iqm_interval`) and ``seed_mean_normalized_scores`` (one mean a
    seed); a controller run once has ``num_seeds`` 1 and no interval.
    """
    for suite in dict.fromkeys(r["suite"] for r in rows if r["env"] == ENV):
        optimum = suite_optima(suite)
        zero = results.get((ENV, suite, "passive"))
        if optimum is None or zero is None:
            continue
        from baselines.optimum import normalized_scores

        count = min(len(optimum), len(zero["metrics"]))
        zero_peaks = _peaks(zero["metrics"], count)
        for row in (r for r in rows if r["env"] == ENV and r["suite"] == suite):
            result = results[(ENV, suite, row["controller"])]
            runs = result.get("seed_metrics") or [result["metrics"]]
            scores = np.array([normalized_scores(suite, _peaks(m, count), zero_peaks) for m in runs], dtype=float)
            center, low, high = iqm_interval(scores)
            row.update(
                mean_normalized_score=float(scores.mean()),
                iqm_normalized_score=center,
                per_drop_optimum_W=float(np.mean(optimum[:count])),
                num_scored_drops=count,
                num_seeds=len(runs),
            )
            if len(runs) > 1:
                row.update(iqm_ci_low=low, iqm_ci_high=high, seed_mean_normalized_scores=scores.mean(axis=1).tolist())


def derive(rows: list[dict], results: dict) -> None:
    """The figures across rows and drops: :func:`growth_over_v0` and :func:`add_scores`."""
    growth_over_v0(rows)
    add_scores(rows, results)


def targets(rows: list[dict]) -> list:
    """The laboratory targets (:func:`baselines.targets.drop_targets`) and the in-service contest's
    (:func:`baselines.targets.contest_targets`)."""
    return drop_targets(rows) + contest_targets(rows)


def plots(out: Path, results: dict) -> list[Path]:
    """Force–stroke loops over the ideal rectangle and time histories (nominal), Monte-Carlo histograms."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gear_env.metrics import ideal_peak_force

    paths = []
    nominal = {k[2]: v for k, v in results.items() if k[:2] == (ENV, "nominal") and v["trace"] is not None}
    if nominal:
        suite = next(s for s in SUITES if s.name == "nominal")
        config = suite.config
        scales = calibration(suite)["scales"]
        ideal = ideal_peak_force(config) / config.drop.weight
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
        for ax, column, label in ((axes[0], 3, "strut force"), (axes[1], 4, "ground force")):
            smax = scales["stroke"] / 0.0254
            ax.plot([0, smax, smax], [ideal, ideal, 0], "k--", lw=1.5, label=f"ideal ({ideal:.2f} W)")
            for name, value in nominal.items():
                trace = value["trace"][:, 0]
                stroke = trace[:, 0] * scales["stroke"] / 0.0254
                rate = trace[:, 1]
                end = int(np.argmax((rate[:-1] > 0) & (rate[1:] <= 0) & (np.arange(len(rate) - 1) > 5))) + 2
                ax.plot(stroke[:end], trace[:end, column], label=name)
            ax.set_xlabel("stroke (in)")
            ax.set_title(f"{label}, first compression, nominal drop")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("force / W")
        axes[1].legend(fontsize=8)
        fig.tight_layout()
        paths.append(out / "drop_force_stroke.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)

        fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
        for name, value in nominal.items():
            trace = value["trace"][:, 0]
            t = np.arange(len(trace)) * config.time_step
            axes[0].plot(t, trace[:, 4], label=name)
            axes[1].plot(t, trace[:, 0] * scales["stroke"] / 0.0254, label=name)
            axes[2].plot(t, trace[:, 8], label=name)
        axes[0].axhline(ideal, color="k", ls="--", lw=1)
        axes[0].set_ylabel("ground force / W")
        axes[1].set_ylabel("stroke (in)")
        axes[2].set_ylabel("action (area command)")
        axes[2].set_xlabel("time (s)")
        for ax in axes:
            ax.grid(alpha=0.3)
            ax.set_xlim(0, 0.8)
        axes[0].legend(fontsize=8)
        fig.tight_layout()
        paths.append(out / "drop_time_histories.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)

    mc = {k[2]: v for k, v in results.items() if k[:2] == (ENV, "monte_carlo")}
    if mc:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        every = np.concatenate([[m["peak_ground_force_W"] for m in v["metrics"]] for v in mc.values()])
        bins = np.linspace(every.min(), every.max(), 40)
        for name, value in mc.items():
            peak = np.array([m["peak_ground_force_W"] for m in value["metrics"]])
            ratio = np.array([m["ideal_ratio"] for m in value["metrics"]])
            axes[0].hist(peak, bins=bins, histtype="step", lw=1.5, label=name)
            axes[1].hist(ratio, bins=40, histtype="step", lw=1.5, label=name)
        axes[0].set_xlabel("peak ground force / W")
        axes[1].set_xlabel("peak / ideal peak force")
        for ax in axes:
            ax.set_ylabel("drops")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"Monte-Carlo suite ({len(every) // max(len(mc), 1)} drops)")
        fig.tight_layout()
        paths.append(out / "drop_monte_carlo.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


BENCH = EnvBench(
    name=ENV,
    suites=SUITES,
    make_env=make_env,
    calibration=calibration,
    summarize=summarize,
    plots=plots,
    targets=targets,
    history_suites=("nominal",),
    table=TABLE,
    unit="drops",
    derive=derive,
    scored_size=scored_size,
)
