"""The Retraction baselines: interface, the issue's targets (regression) and the benchmark's schema."""

import json

import numpy as np
import pytest

pytest.importorskip("control")
pytest.importorskip("tqdm")

from test_baselines_results import check_committed_leaderboard  # noqa: E402

from baselines import benchmark  # noqa: E402
from baselines import retraction as rx  # noqa: E402
from baselines.controller import CONTROLLERS, controller_names, load_plugins, make_controller, rollout  # noqa: E402
from gear_env import presets  # noqa: E402
from gear_env.envs.retraction import RetractionVectorEnv, observation_scales  # noqa: E402

NAMES = ("pid", "lqr")
CONFIG = presets.F15_RETRACTION
RANGES = benchmark.RETRACTION_MONTE_CARLO_RANGES


def test_the_old_observation_scales_is_a_deprecated_alias_of_the_envs():
    with pytest.deprecated_call(match="gear_env.envs.retraction.observation_scales"):
        assert rx.observation_scales(CONFIG) == observation_scales(CONFIG)
    assert make_controller("Retraction", "pid", CONFIG).scales == observation_scales(CONFIG)


@pytest.fixture(scope="module")
def nominal():
    """Metrics of one nominal retraction per controller."""
    out = {}
    for name in NAMES:
        env = RetractionVectorEnv(1, CONFIG, record_metrics=True)
        metrics, _ = rollout(env, make_controller("Retraction", name, CONFIG), seed=0)
        out[name] = metrics[0]
    return out


def test_registry():
    assert set(NAMES) <= set(CONTROLLERS["Retraction"])


@pytest.mark.parametrize("name", NAMES)
def test_single_and_batched_give_the_same_actions(name):
    n = 3
    env = RetractionVectorEnv(n, CONFIG, record_metrics=False, **RANGES)
    obs, _ = env.reset(seed=5)
    batched = make_controller("Retraction", name, CONFIG)
    singles = [make_controller("Retraction", name, CONFIG) for _ in range(n)]
    batched.reset(n)
    for _ in range(300):
        actions = batched.act(obs)
        assert actions.shape == (n, 1) and actions.dtype == np.float32
        assert np.all(np.isfinite(actions)) and np.all(np.abs(actions) <= 1.0)
        for i, single in enumerate(singles):
            np.testing.assert_allclose(single.act(obs[i]), actions[i], rtol=0, atol=1e-6)
        obs, *_ = env.step(actions)
        assert np.all(np.isfinite(obs))


def test_designs_have_margins():
    design = rx.pid_design(CONFIG)
    assert design["kd"] == 0.0 and design["kp"] > 0 and design["ki"] > 0
    for point in design["margins"]:
        assert 50.0 <= point["phase_margin"] <= 65.0
        assert 100.0 <= point["crossover"] <= 150.0
    schedule = rx.lqr_schedule(CONFIG, rx.DESIGN_TIME_FRACTION, tuple(rx.LQR_WEIGHTS.values()))
    assert all(np.abs(p).max() < 1.0 for p in schedule["poles"])
    assert np.all(np.diff(schedule["angles"]) > 0)


def test_target_lqr_tracks_better_than_pid(nominal):
    assert nominal["lqr"]["force_rms_error"] < nominal["pid"]["force_rms_error"]
    # Regression numbers (N): 182.6 and 204.8 when written.
    assert nominal["lqr"]["force_rms_error"] < 190.0
    assert nominal["pid"]["force_rms_error"] < 215.0


@pytest.mark.parametrize("name", NAMES)
def test_target_stows_in_time_within_supply(nominal, name):
    m = nominal[name]
    assert m["reached_uplock"]
    assert m["retraction_time"] <= CONFIG.nominal_time
    assert m["peak_pressure"] <= CONFIG.actuator.supply_pressure
    assert np.isfinite(m["force_rms_error"])


@pytest.mark.usefixtures("restore_agent_registry")
def test_benchmark_quick_writes_the_schema(tmp_path):
    shipped = set(load_plugins()) & set(controller_names("Retraction"))
    assert shipped == {"agent:td3"}  # agents/policies/Retraction_td3, registered by the agents plugin (the rl extra)
    assert benchmark.main(["--quick", "--env", "Retraction", "--out", str(tmp_path), "--no-plots"]) == 0
    rows = json.loads((tmp_path / "results.json").read_text())
    keys = {"env", "suite", "controller", "force_rms_error", "peak_actuator_force", "uplock_rate",
            "mean_retraction_time", "peak_pressure_ratio"}  # fmt: skip
    v0 = {"nominal", "nose_high", "high_airspeed", "monte_carlo"}
    assert {r["suite"] for r in rows} == v0 | {f"in_service_{name}" for name in v0}  # Retraction-v1's too
    # The classical controllers, and the shipped Retraction policies (with the RL extra) with their targets.
    assert {r["controller"] for r in rows} == set(CONTROLLERS["Retraction"]) | shipped
    report = (tmp_path / "results.md").read_text()
    for name in shipped:
        assert f"Retraction: {name} (nominal): lower force-path RMS error than PID" in report
    for row in rows:
        assert keys <= set(row) and row["env"] == "Retraction"
        assert row["force_rms_error"] > 0 and 0.0 <= row["uplock_rate"] <= 1.0
    # The committed docs/results/Retraction.md is what this code writes, on the suites of full size.
    check_committed_leaderboard("Retraction", tmp_path)
