"""The benchmark that ranks every controller: ``python -m baselines.benchmark`` (``gear-env-benchmark``).

For each environment (:data:`ENVS`: ``DropTest``, ``Retraction``, ``Actuator``), each scenario
suite runs every registered controller (:data:`baselines.controller.CONTROLLERS`, plus any ``agent:<algo>`` passed with
``--controllers``) on the environment's native vector env, one batch per suite, and writes a
leaderboard: a terminal table, ``results.md``, ``results.csv``, ``results.json`` (one row per
``(env, suite, controller)``) and PNG plots, and checks the issue's targets.

Options: ``--quick`` (small Monte-Carlo suite, for tests), ``--out DIR`` (``results/``),
``--env NAME`` (repeatable filter), ``--controllers a,b,agent:ppo`` (default: all registered),
``--no-plots``.
"""

import argparse
import csv
import json
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from baselines import actuator as _actuator_controllers  # noqa: F401  (registers the Actuator controllers)
from baselines import drop_test as _drop_controllers  # noqa: F401  (registers the DropTest controllers)
from baselines import retraction as _retraction_controllers  # noqa: F401  (registers the Retraction controllers)
from baselines.controller import AGENT_PREFIX, controller_names, make_controller, rollout
from gear_env import presets


@dataclass(frozen=True)
class Suite:
    """One scenario suite: a nominal config, how many drops, and the randomization around it.

    Attributes:
        name: the suite's name in the leaderboard.
        config: the nominal configuration (what controllers are designed on).
        num_envs: sub-environments (one episode each), ``quick_num_envs`` under ``--quick``.
        ranges: randomization keywords of the environment (``sink_rate_range=...``).
        seed: the reset seed (sub-environment ``i`` gets ``seed + i``).
        description: one line for the report.
    """

    name: str
    config: object
    num_envs: int = 1
    quick_num_envs: int | None = None
    ranges: dict = field(default_factory=dict)
    seed: int = 0
    description: str = ""

    def size(self, quick: bool) -> int:
        return self.quick_num_envs if quick and self.quick_num_envs else self.num_envs


@dataclass
class EnvBench:
    """What the benchmark needs of an environment: its suites, how to build its vector env and the
    controllers' calibration, how to summarize episode metrics, its plots and its targets."""

    name: str
    suites: list
    make_env: Callable  # (suite, num_envs) -> vector env
    calibration: Callable  # (suite) -> dict of keyword arguments for the controller factories
    summarize: Callable  # (list of metrics dicts, suite) -> dict of row fields
    plots: Callable | None = None  # (out_dir, results) -> list of paths
    targets: Callable | None = None  # (rows) -> list of (target, holds, detail)
    history_suites: tuple = ()  # suites whose observation history is kept for the plots


# DropTest --------------------------------------------------------------------------------------------------

#: The Monte-Carlo spread: sink rate 8–12 ft/s, sprung mass ±15 %, lift 0 to the weight, seal
#: friction 0.05–0.15, gas preload ±10 %.
MONTE_CARLO_RANGES = {
    "sink_rate_range": (2.4384, 3.6576),
    "sprung_mass_scale_range": (0.85, 1.15),
    "lift_ratio_range": (0.0, 1.0),
    "friction_coefficient_range": (0.05, 0.15),
    "extended_pressure_scale_range": (0.9, 1.1),
}

DROP_SUITES = [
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
]


def _drop_env(suite: Suite, num_envs: int):
    from gear_env.envs.drop_test import DropTestVectorEnv

    return DropTestVectorEnv(num_envs, suite.config, record_metrics=True, **suite.ranges)


def _drop_calibration(suite: Suite) -> dict:
    from gear_env.envs.drop_test import observation_scales

    return {"scales": observation_scales(suite.config, suite.ranges.get("sink_rate_range"))}


def _drop_summary(metrics: list[dict], suite: Suite | None = None) -> dict:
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
        "mean_peak_strut_force_W": float(column("peak_strut_force_W").mean()),
        "mean_efficiency": float(column("efficiency").mean()),
        "bottoming_rate": float(column("bottomed").mean()),
        "bounce_rate": float(column("bounced").mean()),
        "mean_max_stroke": float(column("max_stroke").mean()),
        "mean_settling_time": float(np.nanmean(settling)) if np.isfinite(settling).any() else math.nan,
    }


def _row(rows, suite, controller):
    for row in rows:
        if row["env"] == "DropTest" and row["suite"] == suite and row["controller"] == controller:
            return row
    return None


#: The semi-active (feedback) controllers of the DropTest targets.
SEMI_ACTIVE = ("force_tracking", "skyhook", "lqr")


def drop_targets(rows: list[dict]) -> list[tuple[str, bool, str]]:
    """The issue's DropTest targets against the best fixed orifice (``passive``)."""
    out = []

    def peak(suite, name):
        row = _row(rows, suite, name)
        return None if row is None else row["mean_peak_ground_force_W"]

    base = _row(rows, "nominal", "passive")
    pin = _row(rows, "nominal", "metering_pin")
    if base and pin:
        gain = 1.0 - pin["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
        ok = gain >= 0.05 and pin["bottoming_rate"] == 0.0
        out.append(
            (
                "nominal: metering pin >= 5 % below the best fixed orifice, no bottoming",
                ok,
                f"{pin['mean_peak_ground_force_W']:.3f} W vs {base['mean_peak_ground_force_W']:.3f} W "
                f"({100 * gain:.1f} % lower; passive {base['mean_ideal_ratio']:.3f}x ideal), "
                f"bottomed {pin['bottoming_rate']:.0%}",
            )
        )
    for suite, need, label in (("nominal", 0.10, "nominal"), ("monte_carlo", 0.15, "monte_carlo")):
        base = _row(rows, suite, "passive")
        semi = [r for r in (_row(rows, suite, n) for n in SEMI_ACTIVE) if r is not None]
        if not (base and semi):
            continue
        best = min(semi, key=lambda r: r["mean_peak_ground_force_W"])
        gain = 1.0 - best["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
        if suite == "nominal":
            ok = gain >= need and best["bottoming_rate"] == 0.0
            rule = "no bottoming"
        else:
            ok = gain >= need and best["bottoming_rate"] <= base["bottoming_rate"]
            rule = "no more bottoming"
        out.append(
            (
                f"{label}: best semi-active >= {need:.0%} below the best fixed orifice, {rule}",
                ok,
                f"{best['controller']} {best['mean_peak_ground_force_W']:.3f} W vs passive "
                f"{base['mean_peak_ground_force_W']:.3f} W ({100 * gain:.1f} % lower), bottoming "
                f"{best['bottoming_rate']:.1%} vs {base['bottoming_rate']:.1%}",
            )
        )
    return out


def drop_plots(out: Path, results: dict) -> list[Path]:
    """Force–stroke loops over the ideal rectangle and time histories (nominal), Monte-Carlo histograms."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gear_env.metrics import ideal_peak_force

    paths = []
    nominal = {k[2]: v for k, v in results.items() if k[:2] == ("DropTest", "nominal") and v["trace"] is not None}
    if nominal:
        config = next(s for s in DROP_SUITES if s.name == "nominal").config
        scales = _drop_calibration(next(s for s in DROP_SUITES if s.name == "nominal"))["scales"]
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

    mc = {k[2]: v for k, v in results.items() if k[:2] == ("DropTest", "monte_carlo")}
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


#: Environments of the benchmark; Retraction and Actuator append theirs.
ENVS: dict[str, EnvBench] = {
    "DropTest": EnvBench(
        name="DropTest",
        suites=DROP_SUITES,
        make_env=_drop_env,
        calibration=_drop_calibration,
        summarize=_drop_summary,
        plots=drop_plots,
        targets=drop_targets,
        history_suites=("nominal",),
    )
}

#: Columns of the terminal and Markdown tables (DropTest; :data:`TABLES` for the others).
TABLE = (
    ("suite", "suite", "{}"),
    ("controller", "controller", "{}"),
    ("mean_peak_ground_force_W", "peak Fg/W", "{:.3f}"),
    ("mean_ideal_ratio", "peak/ideal", "{:.3f}"),
    ("mean_efficiency", "efficiency", "{:.3f}"),
    ("bottoming_rate", "bottomed", "{:.1%}"),
    ("bounce_rate", "bounced", "{:.1%}"),
    ("mean_max_stroke", "max stroke (m)", "{:.4f}"),
    ("num_drops", "drops", "{}"),
)


def _cell(fmt, value):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return fmt.format(value)


def _format(rows, markdown):
    table = TABLES.get(rows[0]["env"], TABLE) if rows else TABLE
    header = [label for _, label, _ in table]
    lines = [[_cell(fmt, row.get(key, "")) for key, _, fmt in table] for row in rows]
    if markdown:
        out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        return "\n".join(out + ["| " + " | ".join(line) + " |" for line in lines])
    widths = [max(len(h), *(len(line[j]) for line in lines)) for j, h in enumerate(header)]
    text = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    text.append("  ".join("-" * w for w in widths))
    text += ["  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)) for line in lines]
    return "\n".join(text)


# Retraction ------------------------------------------------------------------------------------------------

_DEG = math.pi / 180.0
#: The Retraction Monte-Carlo spread: pitch 0-20°, load factor 0.8-1.5, airspeed 60-100 m/s, hinge friction
#: ×0.5-2, supply 2,700-3,000 psi.
RETRACTION_MONTE_CARLO_RANGES = {
    "pitch_attitude_range": (0.0, 20.0 * _DEG),
    "load_factor_range": (0.8, 1.5),
    "airspeed_range": (60.0, 100.0),
    "hinge_friction_scale_range": (0.5, 2.0),
    "supply_pressure_range": (2700.0 * 6894.757293168361, 3000.0 * 6894.757293168361),
}


def _retraction_config(**loads):
    from dataclasses import replace

    base = presets.F15_RETRACTION
    return replace(base, loads=replace(base.loads, **loads))


RETRACTION_SUITES = [
    Suite("nominal", presets.F15_RETRACTION, description="the preset: 12° nose-up, 1 g, 80 m/s"),
    Suite(
        "nose_high",
        presets.F15_RETRACTION,
        ranges={"pitch_attitude_range": (20.0 * _DEG, 20.0 * _DEG), "load_factor_range": (1.3, 1.3)},
        description="steep climb-out: 20° nose-up pulling 1.3 g (controllers designed on the nominal)",
    ),
    Suite(
        "high_airspeed",
        presets.F15_RETRACTION,
        ranges={"airspeed_range": (100.0, 100.0)},
        description="late retraction at 100 m/s (195 kt)",
    ),
    Suite(
        "monte_carlo",
        presets.F15_RETRACTION,
        num_envs=256,
        quick_num_envs=16,
        ranges=RETRACTION_MONTE_CARLO_RANGES,
        seed=2024,
        description="256 retractions: pitch 0-20°, load factor 0.8-1.5, airspeed 60-100 m/s, hinge friction "
        "×0.5-2, supply 2,700-3,000 psi",
    ),
]


def _retraction_env(suite: Suite, num_envs: int):
    from gear_env.envs.retraction import RetractionVectorEnv

    return RetractionVectorEnv(num_envs, suite.config, record_metrics=True, **suite.ranges)


def _retraction_calibration(suite: Suite) -> dict:
    return {"scales": _retraction_controllers.observation_scales(suite.config)}


def _retraction_summary(metrics: list[dict], suite: Suite | None = None) -> dict:
    def column(key):
        return np.array([m[key] for m in metrics], dtype=float)

    times = column("retraction_time")
    supply = presets.F15_RETRACTION.actuator.supply_pressure
    if suite is not None:
        supply = suite.ranges.get("supply_pressure_range", (suite.config.actuator.supply_pressure,))[0]
    return {
        "num_episodes": len(metrics),
        "force_rms_error": float(column("force_rms_error").mean()),
        "max_force_rms_error": float(column("force_rms_error").max()),
        "peak_actuator_force": float(column("peak_actuator_force").mean()),
        "max_peak_actuator_force": float(column("peak_actuator_force").max()),
        "uplock_rate": float(column("reached_uplock").mean()),
        "mean_retraction_time": float(np.nanmean(times)) if np.isfinite(times).any() else math.nan,
        "max_retraction_time": float(np.nanmax(times)) if np.isfinite(times).any() else math.nan,
        # Largest peak |P_L| over the lowest supply pressure of the suite (conservative under randomization).
        "peak_pressure_ratio": float(column("peak_pressure").max() / supply),
    }


def _env_row(rows, env, suite, controller):
    for row in rows:
        if row["env"] == env and row["suite"] == suite and row["controller"] == controller:
            return row
    return None


def retraction_targets(rows: list[dict]) -> list[tuple[str, bool, str]]:
    """Nominal: the LQR tracks the force path with a lower RMS error than the PID; both stow within the
    nominal time (7 s) with the load pressure within the supply."""
    pid, lqr = (_env_row(rows, "Retraction", "nominal", n) for n in ("pid", "lqr"))
    if not (pid and lqr):
        return []
    nominal = presets.F15_RETRACTION.nominal_time
    out = [
        (
            "nominal: LQR force RMS error below the PID's",
            lqr["force_rms_error"] < pid["force_rms_error"],
            f"lqr {lqr['force_rms_error']:.1f} N vs pid {pid['force_rms_error']:.1f} N",
        )
    ]
    for row in (pid, lqr):
        ok = row["uplock_rate"] == 1.0 and row["max_retraction_time"] <= nominal and row["peak_pressure_ratio"] <= 1.0
        out.append(
            (
                f"nominal: {row['controller']} stows within {nominal:g} s, pressure within the supply",
                ok,
                f"up-lock {row['uplock_rate']:.0%} at {row['mean_retraction_time']:.3f} s, peak pressure "
                f"{row['peak_pressure_ratio']:.3f} P_s",
            )
        )
    return out


def retraction_plots(out: Path, results: dict) -> list[Path]:
    """The force–displacement path of each controller over ``F_ref`` (nominal) and the force error in time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nominal = {k[2]: v for k, v in results.items() if k[:2] == ("Retraction", "nominal") and v["trace"] is not None}
    if not nominal:
        return []
    config = presets.F15_RETRACTION
    scales = _retraction_controllers.observation_scales(config)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    first = True
    for name, value in nominal.items():
        trace = value["trace"][:, 0]
        live = np.isfinite(trace[:, -1])
        stroke = trace[live, 2] * scales["stroke"]
        force = trace[live, 3] * scales["force"] / 1e3
        ref = trace[live, 5] * scales["force"] / 1e3
        t = np.arange(live.sum()) * config.time_step
        if first:
            axes[0].plot(stroke, ref, "k--", lw=2, label="F_ref(y)")
            first = False
        axes[0].plot(stroke, force, label=name)
        axes[1].plot(t, force - ref, label=name)
    axes[0].set_xlabel("stroke y (m)")
    axes[0].set_ylabel("actuator force (kN)")
    axes[0].set_title("force-displacement path, nominal retraction")
    axes[1].set_xlabel("time (s)")
    axes[1].set_ylabel("F - F_ref (kN)")
    axes[1].set_title("force error")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "retraction_force_displacement.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


# Actuator --------------------------------------------------------------------------------------------------


def _actuator_config(model: str):
    from dataclasses import replace

    base = presets.PAPER_ACTUATOR_TEST
    return replace(base, actuator=replace(base.actuator, model=model))


ACTUATOR_SUITES = [
    Suite("paper", _actuator_config("compressible"), ranges={"reference": "paper"},
          description="compressible plant, the paper's half-sine stroke (4 in)"),
    Suite("step", _actuator_config("compressible"), ranges={"reference": "step"},
          description="compressible plant, a 4 in step"),
    Suite("paper_simple", _actuator_config("simple"), ranges={"reference": "paper"},
          description="simple plant, the paper's half-sine stroke"),
    Suite("step_simple", _actuator_config("simple"), ranges={"reference": "step"},
          description="simple plant, a 4 in step"),
]  # fmt: skip


def _actuator_env(suite: Suite, num_envs: int):
    from gear_env.envs.actuator import ActuatorVectorEnv

    return ActuatorVectorEnv(num_envs, suite.config, record_metrics=True, **suite.ranges)


def _actuator_calibration(suite: Suite) -> dict:
    return {"scales": _actuator_controllers.observation_scales(suite.config)}


def _actuator_summary(metrics: list[dict], suite: Suite | None = None) -> dict:
    def column(key):
        return np.array([m[key] for m in metrics], dtype=float)

    return {
        "num_episodes": len(metrics),
        "rms_error": float(column("rms_error").mean()),
        "final_error": float(np.abs(column("final_error")).mean()),
        "peak_displacement": float(column("peak_displacement").mean()),
        "peak_pressure": float(column("peak_pressure").max()),
    }


def actuator_targets(rows: list[dict]) -> list[tuple[str, bool, str]]:
    """The simple-model designs degrade on the compressible plant (RMS error at least 1.5 times the own design's)."""
    out = []
    for suite in ("paper", "step"):
        for law in ("pid", "lqr"):
            own, simple = (_env_row(rows, "Actuator", suite, n) for n in (law, law + "_simple_design"))
            if own and simple:
                ratio = simple["rms_error"] / max(own["rms_error"], 1e-12)
                out.append(
                    (
                        f"{suite}: {law} designed on the simple model degrades on the compressible plant",
                        ratio >= 1.5,
                        f"{simple['rms_error'] * 1e3:.2f} mm vs {own['rms_error'] * 1e3:.2f} mm ({ratio:.1f}x)",
                    )
                )
    return out


def actuator_plots(out: Path, results: dict) -> list[Path]:
    """Tracking time histories of every controller, one panel per suite."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    suites = [s for s in ACTUATOR_SUITES if any(k[:2] == ("Actuator", s.name) and v["trace"] is not None
                                                 for k, v in results.items())]  # fmt: skip
    if not suites:
        return []
    fig, axes = plt.subplots(len(suites), 1, figsize=(10, 3.2 * len(suites)), squeeze=False)
    for ax, suite in zip(axes[:, 0], suites, strict=True):
        scales = _actuator_controllers.observation_scales(suite.config)
        dt = suite.config.duration / math.ceil(suite.config.duration / suite.config.time_step - 1e-9)
        first = True
        for (env, name_suite, name), value in results.items():
            if (env, name_suite) != ("Actuator", suite.name) or value["trace"] is None:
                continue
            trace = value["trace"][:, 0]
            t = np.arange(len(trace)) * dt
            if first:
                ax.plot(t, trace[:, 4] * scales["amplitude"] / 0.0254, "k--", lw=2, label="reference")
                first = False
            ax.plot(t, trace[:, 1] * scales["amplitude"] / 0.0254, label=name)
        ax.set_title(suite.description)
        ax.set_ylabel("displacement (in)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    fig.tight_layout()
    path = out / "actuator_time_histories.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


ENVS["Retraction"] = EnvBench(
    name="Retraction",
    suites=RETRACTION_SUITES,
    make_env=_retraction_env,
    calibration=_retraction_calibration,
    summarize=_retraction_summary,
    plots=retraction_plots,
    targets=retraction_targets,
    history_suites=("nominal",),
)
ENVS["Actuator"] = EnvBench(
    name="Actuator",
    suites=ACTUATOR_SUITES,
    make_env=_actuator_env,
    calibration=_actuator_calibration,
    summarize=_actuator_summary,
    plots=actuator_plots,
    targets=actuator_targets,
    history_suites=("paper", "step", "paper_simple", "step_simple"),
)

TABLES = {
    "Retraction": (
        ("suite", "suite", "{}"),
        ("controller", "controller", "{}"),
        ("force_rms_error", "F rms err (N)", "{:.1f}"),
        ("peak_actuator_force", "peak F (N)", "{:.0f}"),
        ("uplock_rate", "up-lock", "{:.1%}"),
        ("mean_retraction_time", "time (s)", "{:.3f}"),
        ("max_retraction_time", "max time (s)", "{:.3f}"),
        ("peak_pressure_ratio", "P/P_s", "{:.3f}"),
        ("num_episodes", "episodes", "{}"),
    ),
    "Actuator": (
        ("suite", "suite", "{}"),
        ("controller", "controller", "{}"),
        ("rms_error", "rms err (m)", "{:.5f}"),
        ("final_error", "|final err| (m)", "{:.5f}"),
        ("peak_displacement", "peak y (m)", "{:.4f}"),
        ("peak_pressure", "peak P (Pa)", "{:.0f}"),
        ("num_episodes", "episodes", "{}"),
    ),
}


def run(envs=None, controllers=None, quick=False, out="results", plots=True, progress=True) -> dict:
    """Run the benchmark; returns ``{"rows", "targets", "wall_time", "files"}`` and writes the files to ``out``."""
    from tqdm.auto import tqdm

    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    selected = [ENVS[e] for e in (envs or ENVS)]
    jobs = []
    for bench in selected:
        names = controllers or controller_names(bench.name)
        for suite in bench.suites:
            jobs += [(bench, suite, name) for name in names]
    results, rows = {}, []
    bar = tqdm(jobs, desc="benchmark", unit="run", disable=not progress)
    for bench, suite, name in bar:
        bar.set_postfix_str(f"{bench.name}/{suite.name}/{name}")
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            controller = make_controller(bench.name, name, suite.config, **bench.calibration(suite))
        env = bench.make_env(suite, suite.size(quick))
        metrics, trace = rollout(env, controller, seed=suite.seed, history=suite.name in bench.history_suites)
        env.close()
        summary = bench.summarize(metrics, suite)
        row = {"env": bench.name, "suite": suite.name, "controller": name, **summary}
        row["wall_s"] = time.perf_counter() - t0
        rows.append(row)
        results[(bench.name, suite.name, name)] = {"metrics": metrics, "trace": trace}
    bar.close()

    targets = []
    for bench in selected:
        if bench.targets:
            targets += [(bench.name, *t) for t in bench.targets(rows)]
        targets += [(bench.name, *t) for t in _agent_targets(bench.name, rows)]
    files = _write(out, rows, targets, quick)
    if plots:
        for bench in selected:
            if bench.plots:
                files += bench.plots(out, results)
    wall = time.perf_counter() - start
    return {"rows": rows, "targets": targets, "wall_time": wall, "files": files, "results": results}


def _agent_targets(env: str, rows: list[dict]) -> list[tuple[str, bool, str]]:
    """The RL issue's targets (:func:`agents.evaluate.agent_targets`) for the ``agent:`` controllers ranked."""
    names = list(
        dict.fromkeys(r["controller"] for r in rows if r["env"] == env and r["controller"].startswith(AGENT_PREFIX))
    )
    if not names:
        return []
    from agents.evaluate import agent_targets  # only reached with agents ranked, i.e. with the RL extra

    return agent_targets(env, [r for r in rows if r["env"] == env], names)


def _write(out: Path, rows, targets, quick):
    files = [out / "results.json", out / "results.csv", out / "results.md"]
    clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()} for r in rows]
    files[0].write_text(json.dumps(clean, indent=2) + "\n")
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with files[1].open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)
    lines = ["# Controller leaderboard", ""]
    if quick:
        lines += ["(`--quick`: reduced Monte-Carlo suite)", ""]
    for env in dict.fromkeys(r["env"] for r in rows):
        lines += [f"## {env}", ""]
        bench = ENVS.get(env)
        if bench:
            unit = "drops" if env == "DropTest" else "episodes"
            lines += [f"* `{s.name}`: {s.description} ({s.size(quick)} {unit})" for s in bench.suites] + [""]
        lines += [_format([r for r in rows if r["env"] == env], markdown=True), ""]
    if targets:
        lines += ["## Targets", ""]
        lines += [f"* [{'x' if ok else ' '}] {env}: {what}: {detail}" for env, what, ok, detail in targets]
        lines.append("")
    files[2].write_text("\n".join(lines))
    return files


def _register_shipped_agents() -> list[str]:
    """Rank the trained agents shipped in ``agents/policies/`` too, when the RL extra (SB3, torch) is installed;
    returns their controller names."""
    import importlib.util

    if not all(importlib.util.find_spec(m) for m in ("agents", "stable_baselines3", "torch")):
        return []
    import agents

    return agents.register_agents()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="gear-env-benchmark", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small Monte-Carlo suite (for tests)")
    parser.add_argument("--out", default="results", help="output directory (default: results/)")
    parser.add_argument("--env", action="append", choices=sorted(ENVS), help="only this environment (repeatable)")
    parser.add_argument("--controllers", help="comma-separated controller names (agent:<algo> allowed)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    args = parser.parse_args(argv)
    controllers = [c.strip() for c in args.controllers.split(",")] if args.controllers else None
    _register_shipped_agents()
    report = run(args.env, controllers, args.quick, args.out, plots=not args.no_plots)
    rows = report["rows"]
    for env in dict.fromkeys(r["env"] for r in rows):
        print(f"\n{env}")
        print(_format([r for r in rows if r["env"] == env], markdown=False))
    if report["targets"]:
        print("\nTargets")
        for env, what, ok, detail in report["targets"]:
            print(f"  [{'PASS' if ok else 'FAIL'}] {env}: {what}\n         {detail}")
    print(f"\nwrote {', '.join(str(f) for f in report['files'])}")
    print(f"total wall time {report['wall_time']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
