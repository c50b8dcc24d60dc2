"""The Actuator benchmark: its suites (:data:`SUITES`), summary, leaderboard columns and plots (:data:`BENCH`)."""

from dataclasses import replace
from pathlib import Path

import numpy as np

from baselines import actuator as _controllers  # noqa: F401  (registers the Actuator controllers)
from baselines.benchmark.runner import EnvBench, Suite
from baselines.targets import actuator_targets
from gear_env import presets
from gear_env.registry import spec

ENV = "Actuator"


def _config(model: str):
    base = presets.PAPER_ACTUATOR_TEST
    return replace(base, actuator=replace(base.actuator, model=model))


SUITES = [
    Suite("paper", _config("compressible"), ranges={"reference": "paper"},
          description="compressible plant, the paper's half-sine stroke (4 in)"),
    Suite("step", _config("compressible"), ranges={"reference": "step"},
          description="compressible plant, a 4 in step"),
    Suite("paper_simple", _config("simple"), ranges={"reference": "paper"},
          description="simple plant, the paper's half-sine stroke"),
    Suite("step_simple", _config("simple"), ranges={"reference": "step"},
          description="simple plant, a 4 in step"),
]  # fmt: skip

#: Columns of the leaderboard: ``(row key, header, format)``.
TABLE = (
    ("suite", "suite", "{}"),
    ("controller", "controller", "{}"),
    ("rms_error", "rms err (m)", "{:.5f}"),
    ("final_error", "|final err| (m)", "{:.5f}"),
    ("peak_displacement", "peak y (m)", "{:.4f}"),
    ("peak_pressure", "peak P (Pa)", "{:.0f}"),
    ("num_episodes", "episodes", "{}"),
)


def make_env(suite: Suite, num_envs: int):
    """The suite's vector env of ``num_envs`` tests, reporting metrics."""
    return suite.env_spec(ENV).vector_class(num_envs, suite.config, record_metrics=True, **suite.ranges)


def calibration(suite: Suite) -> dict:
    """The controllers' calibration: the env's observation scales of the suite's nominal config."""
    return {"scales": suite.env_spec(ENV).observation_scales(suite.config)}


def summarize(metrics: list[dict], suite: Suite | None = None) -> dict:
    """One leaderboard row's figures from the tests' metrics."""

    def column(key):
        return np.array([m[key] for m in metrics], dtype=float)

    return {
        "num_episodes": len(metrics),
        "rms_error": float(column("rms_error").mean()),
        "final_error": float(np.abs(column("final_error")).mean()),
        "peak_displacement": float(column("peak_displacement").mean()),
        "peak_pressure": float(column("peak_pressure").max()),
    }


def plots(out: Path, results: dict) -> list[Path]:
    """Tracking time histories of every controller, one panel per suite."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    suites = [s for s in SUITES if any(k[:2] == (ENV, s.name) and v["trace"] is not None
                                       for k, v in results.items())]  # fmt: skip
    if not suites:
        return []
    fig, axes = plt.subplots(len(suites), 1, figsize=(10, 3.2 * len(suites)), squeeze=False)
    for ax, suite in zip(axes[:, 0], suites, strict=True):
        scales = spec(ENV).observation_scales(suite.config)
        dt = suite.config.step
        first = True
        for (env, name_suite, name), value in results.items():
            if (env, name_suite) != (ENV, suite.name) or value["trace"] is None:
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


BENCH = EnvBench(
    name=ENV,
    suites=SUITES,
    make_env=make_env,
    calibration=calibration,
    summarize=summarize,
    plots=plots,
    targets=actuator_targets,
    history_suites=("paper", "step", "paper_simple", "step_simple"),
    table=TABLE,
)
