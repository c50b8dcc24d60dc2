"""The benchmark that ranks every controller: ``python -m baselines.benchmark`` (``gear-env-benchmark``).

For each environment (:data:`ENVS`: ``DropTest`` now; ``Retraction`` and ``Actuator`` append
their own :class:`EnvBench`), each scenario suite runs every registered controller
(:data:`baselines.controller.CONTROLLERS`, plus any ``agent:<algo>`` passed with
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

from baselines import drop_test as _drop_controllers  # noqa: F401  (registers the DropTest controllers)
from baselines.controller import controller_names, make_controller, rollout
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
    summarize: Callable  # (list of metrics dicts) -> dict of row fields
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


def _drop_summary(metrics: list[dict]) -> dict:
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

#: Columns of the terminal and Markdown tables.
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


def _format(rows, markdown):
    header = [label for _, label, _ in TABLE]
    lines = [[fmt.format(row.get(key, "")) for key, _, fmt in TABLE] for row in rows]
    if markdown:
        out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        return "\n".join(out + ["| " + " | ".join(line) + " |" for line in lines])
    widths = [max(len(h), *(len(line[j]) for line in lines)) for j, h in enumerate(header)]
    text = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    text.append("  ".join("-" * w for w in widths))
    text += ["  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)) for line in lines]
    return "\n".join(text)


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
        row = {"env": bench.name, "suite": suite.name, "controller": name, **bench.summarize(metrics)}
        row["wall_s"] = time.perf_counter() - t0
        rows.append(row)
        results[(bench.name, suite.name, name)] = {"metrics": metrics, "trace": trace}
    bar.close()

    targets = []
    for bench in selected:
        if bench.targets:
            targets += [(bench.name, *t) for t in bench.targets(rows)]
    files = _write(out, rows, targets, quick)
    if plots:
        for bench in selected:
            if bench.plots:
                files += bench.plots(out, results)
    wall = time.perf_counter() - start
    return {"rows": rows, "targets": targets, "wall_time": wall, "files": files, "results": results}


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
            lines += [f"* `{s.name}`: {s.description} ({s.size(quick)} drops)" for s in bench.suites] + [""]
        lines += [_format([r for r in rows if r["env"] == env], markdown=True), ""]
    if targets:
        lines += ["## Targets", ""]
        lines += [f"* [{'x' if ok else ' '}] {env}: {what}: {detail}" for env, what, ok, detail in targets]
        lines.append("")
    files[2].write_text("\n".join(lines))
    return files


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="gear-env-benchmark", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small Monte-Carlo suite (for tests)")
    parser.add_argument("--out", default="results", help="output directory (default: results/)")
    parser.add_argument("--env", action="append", choices=sorted(ENVS), help="only this environment (repeatable)")
    parser.add_argument("--controllers", help="comma-separated controller names (agent:<algo> allowed)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    args = parser.parse_args(argv)
    controllers = [c.strip() for c in args.controllers.split(",")] if args.controllers else None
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
