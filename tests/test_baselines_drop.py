"""The DropTest baselines: the controller interface, every controller, the benchmark and the issue's targets."""

import json

import numpy as np
import pytest

pytest.importorskip("control")
pytest.importorskip("scipy")
pytest.importorskip("tqdm")

from test_baselines_results import check_committed_leaderboard  # noqa: E402

from baselines import benchmark  # noqa: E402
from baselines.benchmark import drop_test as drop_bench  # noqa: E402
from baselines.controller import (  # noqa: E402
    CONTROLLERS,
    Controller,
    controller_names,
    load_plugins,
    make_controller,
    register_agent,
    rollout,
)
from gear_env import presets  # noqa: E402
from gear_env.envs.drop_test import DropTestVectorEnv, observation_scales  # noqa: E402
from gear_env.units import STANDARD_GRAVITY  # noqa: E402

NAMES = ("passive", "metering_pin", "force_tracking", "skyhook", "lqr")
RANGES = benchmark.MONTE_CARLO_RANGES


@pytest.fixture(scope="module")
def report(tmp_path_factory, restore_agent_registry_module):
    """``main(["--quick", "--out", tmp])`` once for the module; its rows by (suite, controller)."""
    out = tmp_path_factory.mktemp("bench")
    assert benchmark.main(["--quick", "--env", "DropTest", "--out", str(out)]) == 0
    rows = json.loads((out / "results.json").read_text())
    return out, {(r["suite"], r["controller"]): r for r in rows}


def test_registry_has_every_drop_controller():
    assert set(NAMES) <= set(CONTROLLERS["DropTest"])
    for name in NAMES:
        controller = make_controller("DropTest", name, presets.F15_DROP_TEST)
        assert isinstance(controller, Controller) and controller.name == name


def test_controllers_resolve_without_importing_their_module():
    """A fresh interpreter that imports only the registry (as ``agents.load(...).controller`` does) finds them."""
    import subprocess
    import sys

    code = (
        "from baselines.controller import controller_names, make_controller\n"
        "from gear_env import presets\n"
        "assert make_controller('DropTest', 'force_tracking', presets.F15_DROP_TEST).name == 'force_tracking'\n"
        "assert {'pid', 'lqr'} <= set(controller_names('Retraction')) and 'pid' in controller_names('Actuator')\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


@pytest.mark.parametrize("name", NAMES)
def test_single_and_batched_give_the_same_actions(name):
    config = presets.F15_DROP_TEST
    scales = observation_scales(config, RANGES["sink_rate_range"])
    n = 3
    env = DropTestVectorEnv(n, config, record_metrics=False, **RANGES)
    obs, _ = env.reset(seed=7)
    batched = make_controller("DropTest", name, config, scales=scales)
    singles = [make_controller("DropTest", name, config, scales=scales) for _ in range(n)]
    batched.reset(n)
    for single in singles:
        single.reset()
    for _ in range(250):
        actions = batched.act(obs)
        assert actions.shape == (n, 1) and actions.dtype == np.float32
        assert np.all(np.isfinite(actions)) and np.all(np.abs(actions) <= 1.0)
        for i, single in enumerate(singles):
            one = single.act(obs[i])
            assert one.shape == (1,)
            np.testing.assert_allclose(one, actions[i], rtol=0, atol=1e-6)
        obs, *_ = env.step(actions)
        assert np.all(np.isfinite(obs))


def test_reset_clears_state():
    config = presets.F15_DROP_TEST
    controller = make_controller("DropTest", "force_tracking", config)
    env = DropTestVectorEnv(1, config, record_metrics=True)
    first, trace1 = rollout(env, controller, seed=0, history=True)
    second, trace2 = rollout(env, controller, seed=0, history=True)
    np.testing.assert_array_equal(trace1, trace2)
    assert first == second


def test_force_tracking_public_estimates_and_state_arrays():
    """What a residual policy reads of its base: the estimates (read-only) and the state arrays."""
    config = presets.F15_DROP_TEST
    controller = make_controller("DropTest", "force_tracking", config)
    env = DropTestVectorEnv(2, config, record_metrics=False)
    obs, _ = env.reset(seed=0)
    for _ in range(60):
        obs, *_ = env.step(controller.act(obs))
    state = controller.state_arrays()
    for public, key in (("lift_estimate", "_s_lift"), ("mass_estimate", "_s_mass"),
                        ("flat_force_target", "_s_flat_force")):  # fmt: skip
        value = getattr(controller, public)
        np.testing.assert_array_equal(value, state[key])
        assert value.shape == (2,) and not value.flags.writeable
    assert np.all(controller.flat_force_target > 0) and np.allclose(controller.mass_estimate, controller.sprung_mass)


def test_unknown_controller_and_agent_hook():
    with pytest.raises(KeyError):
        make_controller("DropTest", "nope", presets.F15_DROP_TEST)
    with pytest.raises(KeyError, match="agent"):
        make_controller("DropTest", "agent:nothing", presets.F15_DROP_TEST)


def test_committed_leaderboard_is_what_the_code_writes(report):
    check_committed_leaderboard("DropTest", report[0])


def test_results_schema(report):
    out, rows = report
    # The classical controllers, and the shipped DropTest policies (with the RL extra) with their targets.
    shipped = set(load_plugins()) & set(controller_names("DropTest"))
    assert shipped == {"agent:sac"}  # agents/policies/DropTest_sac, registered by the agents plugin (the rl extra)
    keys = {
        "env",
        "suite",
        "controller",
        "mean_peak_ground_force_W",
        "mean_ideal_ratio",
        "mean_bound_ratio",
        "mean_efficiency",
        "bottoming_rate",
        "bounce_rate",
        "mean_max_stroke",
    }
    laboratory = {"nominal", "far25_limit", "far25_reserve", "monte_carlo"}
    assert {s for s, _ in rows} == laboratory | {f"in_service_{s}" for s in laboratory}
    assert {c for _, c in rows} == set(CONTROLLERS["DropTest"]) | shipped
    results_md = (out / "results.md").read_text()
    for name in shipped:
        assert f"DropTest: {name}: Monte-Carlo mean >= 20% below the best fixed orifice" in results_md
    in_service = {"mean_peak_drag_force", "mean_peak_drag_force_W", "mean_spin_up_time", "peak_growth_over_v0"}
    # The normalized scores on the suites with optima (none before baselines.optimum records them), 0 for passive.
    scored = {s.name: len(o) for s in benchmark.DROP_SUITES if (o := drop_bench.suite_optima(s.name)) is not None}
    score = {"mean_normalized_score", "iqm_normalized_score", "per_drop_optimum_W", "num_scored_drops", "num_seeds"}
    for (suite, controller), row in rows.items():
        assert keys <= set(row)
        assert score & set(row) == (score if suite in scored else set())
        if suite in scored:
            assert row["num_scored_drops"] == min(scored[suite], row["num_drops"])
            if controller == "passive":
                assert row["mean_normalized_score"] == row["iqm_normalized_score"] == 0.0
        assert 1.0 < row["mean_bound_ratio"] < row["mean_ideal_ratio"]
        assert row["env"] == "DropTest"
        assert np.isfinite(row["mean_peak_ground_force_W"]) and row["mean_peak_ground_force_W"] > 0
        version = "v1" if suite.startswith("in_service_") else "v0"
        assert row["env_id"] == f"gear_env/DropTest-{version}"
        assert in_service & set(row) == (in_service if version == "v1" else set())
        if version == "v1":  # the growth over the v0 suite of the same drops
            v0 = rows[suite.removeprefix("in_service_"), controller]["mean_peak_ground_force_W"]
            assert row["peak_growth_over_v0"] == pytest.approx(row["mean_peak_ground_force_W"] / v0 - 1.0, rel=1e-12)
            assert 0.5 < row["mean_peak_drag_force_W"] < 1.5 and 0.01 < row["mean_spin_up_time"] < 0.05
    for name in ("results.md", "results.csv", "drop_force_stroke.png", "drop_time_histories.png"):
        assert (out / name).stat().st_size > 0
    assert rows["monte_carlo", "passive"]["num_drops"] >= 32


def _peak(rows, suite, name):
    return rows[suite, name]["mean_peak_ground_force_W"]


def test_target_metering_pin_nominal(report):
    _, rows = report
    assert _peak(rows, "nominal", "metering_pin") <= 0.95 * _peak(rows, "nominal", "passive")
    assert rows["nominal", "metering_pin"]["bottoming_rate"] == 0.0


def test_target_semi_active_nominal(report):
    _, rows = report
    best = min(("force_tracking", "skyhook", "lqr"), key=lambda n: _peak(rows, "nominal", n))
    assert _peak(rows, "nominal", best) <= 0.90 * _peak(rows, "nominal", "passive")
    assert rows["nominal", best]["bottoming_rate"] == 0.0
    # The floor is a floor.
    assert rows["nominal", best]["mean_ideal_ratio"] > 1.0


def test_target_semi_active_monte_carlo(report):
    _, rows = report
    best = min(("force_tracking", "skyhook", "lqr"), key=lambda n: _peak(rows, "monte_carlo", n))
    assert _peak(rows, "monte_carlo", best) <= 0.85 * _peak(rows, "monte_carlo", "passive")
    assert rows["monte_carlo", best]["bottoming_rate"] <= rows["monte_carlo", "passive"]["bottoming_rate"]


def test_passive_is_the_optimum_on_the_nominal_drop():
    from baselines.drop_test import best_fixed_orifice
    from gear_env.simulate import drop_tests

    config = presets.F15_DROP_TEST
    best = best_fixed_orifice((config,))
    peaks = [r.metrics["peak_ground_force_W"] for r in drop_tests([config] * 3, None)]
    around = [drop_tests([config], best * f)[0].metrics for f in (0.9, 1.0, 1.1)]
    assert around[1]["peak_ground_force_W"] <= min(peaks) + 1e-9  # no worse than the preset's orifice
    assert around[1]["peak_ground_force_W"] <= around[0]["peak_ground_force_W"] + 1e-6 or around[0]["bottomed"]
    assert around[1]["peak_ground_force_W"] <= around[2]["peak_ground_force_W"] + 1e-6 or around[2]["bottomed"]
    assert not around[1]["bottomed"]


def _strut_force_steps(name, config=presets.F15_DROP_TEST):
    """Step-to-step changes of the strut force (``info["strut_force"]``, in W) over the first compression
    of the nominal drop under controller ``name``, and the episode's metrics."""
    env = DropTestVectorEnv(1, config, record_metrics=True)
    controller = make_controller("DropTest", name, config)
    obs, info = env.reset(seed=0)
    controller.reset(1)
    force, ground, rate = [info["strut_force"][0]], [info["ground_force"][0]], [info["stroke_rate"][0]]
    while True:
        obs, _, terminated, truncated, info = env.step(controller.act(obs))
        if terminated[0] or truncated[0]:
            metrics = {k: v[0].item() for k, v in info["metrics"].items() if not k.startswith("_")}
            break
        force.append(info["strut_force"][0])
        ground.append(info["ground_force"][0])
        rate.append(info["stroke_rate"][0])
    force, ground, rate = np.array(force), np.array(ground), np.array(rate)
    start = int(np.argmax(ground > 0.0))
    rising = np.cumsum(rate[start:] > 0.0) > 0
    end = start + int(np.argmax(rising & (rate[start:] <= 0.0)))  # the stroke rate turns back
    assert end > start + 100
    return np.diff(force[start : end + 1]) / config.drop.weight, metrics


def test_lqr_strut_force_does_not_chatter():
    """The discrete LQR (valve lag in the model, weight on the command's rate) commands a smooth strut force.

    The continuous design it replaced swung the strut force by about ±0.8 W from one 1 ms step to the
    next (RMS step 0.33 W over the first compression); force tracking's is about 0.026 W.
    """
    lqr, metrics = _strut_force_steps("lqr")
    tracking, _ = _strut_force_steps("force_tracking")
    rms = float(np.sqrt(np.mean(lqr**2)))
    assert rms <= 0.04
    assert rms <= 1.25 * float(np.sqrt(np.mean(tracking**2)))
    assert float(np.abs(lqr).max()) <= 0.15
    assert metrics["peak_ground_force_W"] <= 2.45 and not metrics["bottomed"]
    assert metrics["efficiency"] >= 0.9


def test_lqr_design(report):
    from baselines.drop_test import lqr_design

    design = lqr_design(presets.F15_DROP_TEST)
    assert design["gains"].shape == (4,)
    assert np.all(np.abs(design["poles"]) < 1.0)  # the discrete closed loop is stable
    _, rows = report
    assert _peak(rows, "nominal", "lqr") <= 2.45 and rows["nominal", "lqr"]["bottoming_rate"] == 0.0
    assert _peak(rows, "monte_carlo", "lqr") <= 2.0
    assert rows["monte_carlo", "lqr"]["bottoming_rate"] <= rows["monte_carlo", "passive"]["bottoming_rate"]


def test_flat_force_stroke_ends_where_the_gas_spring_holds_the_force():
    """A low-energy state spreads its flat force over a shorter stroke, one at whose end the gas spring
    alone holds it; a high-energy state keeps the whole stroke left."""
    from baselines.drop_test import ForceTracking, G
    from gear_env.physics import strut as st

    config = presets.F15_DROP_TEST
    s, drop = config.strut, config.drop
    controller = ForceTracking(config)
    stroke = np.array([0.05, 0.05])
    preload = np.array([1.0, 1.1]) * s.extended_pressure  # the second strut's preload is 10 % off nominal

    def gas(at):
        return st.gas_force(at, s.piston_area, preload, s.extended_volume, s.polytropic_exponent)

    x = {"stroke": stroke, "gas_force": gas(stroke), "ground_force": gas(stroke) + drop.unsprung_mass * G}
    mass = np.full(2, drop.sprung_mass)
    full = (1.0 - controller.margin) * s.max_stroke - stroke
    for v1, lift in ((0.8, 0.9), (1.2, 0.5)):  # low energy: the gas spring ends the stroke
        args = (x, np.full(2, v1), np.zeros(2), np.full(2, lift * drop.weight), mass)
        left = controller.flat_force_stroke(*args)
        assert np.all(left < 0.9 * full)
        force = controller.energy_flat_force(*args, left)
        np.testing.assert_allclose(force, gas(stroke + left) + drop.unsprung_mass * G, rtol=1e-3)
        np.testing.assert_allclose(controller.flat_force(*args), force, rtol=0.0)
    nominal = (x, np.full(2, drop.touchdown_speed), np.zeros(2), np.zeros(2), mass)
    np.testing.assert_allclose(controller.flat_force_stroke(*nominal), full, rtol=0.0)


def test_gas_limited_stroke_lowers_the_peak_only_where_the_gas_spring_limits():
    """Against the same law aimed at the whole stroke left: the same nominal drop (not gas-limited), and a
    lower peak in the FAR 25 limit drop (lift = weight, low energy), where the whole-stroke target ended the
    stroke on the rising gas spring (1.510 W against 1.451 W when measured)."""
    from baselines.drop_test import ForceTracking

    class WholeStroke(ForceTracking):
        def flat_force_stroke(self, x, *estimates):
            return np.maximum((1.0 - self.margin) * self.max_stroke - x["stroke"], 1e-3)

    def peak(controller_type, config):
        env = DropTestVectorEnv(1, config, record_metrics=True)
        metrics, _ = rollout(env, controller_type(config), seed=0)
        return metrics[0]["peak_ground_force_W"], metrics[0]["bottomed"]

    nominal, limit = presets.F15_DROP_TEST, presets.FAR25_LIMIT_DROP
    assert peak(ForceTracking, nominal)[0] == pytest.approx(peak(WholeStroke, nominal)[0], rel=1e-9)
    (gas_limited, bottomed), (whole, _) = peak(ForceTracking, limit), peak(WholeStroke, limit)
    assert gas_limited <= 0.97 * whole and not bottomed


def test_margin_schedule_follows_its_formula_and_is_off_by_default():
    """``stroke_margin``: ``clip(margin + margin_slope·(F/W − 2), 0, 0.1)`` once there is a flat-force target
    ``F``, the plain margin before it and whenever ``margin_slope`` is 0 (the benchmark's law)."""
    config = presets.F15_DROP_TEST
    law = make_controller("DropTest", "force_tracking", config, margin=0.03, margin_slope=0.05)
    law.reset(5)
    weight = (law.sprung_mass + law.unsprung_mass) * STANDARD_GRAVITY
    law._s_flat_force = np.array([0.0, 2.0, 2.4, 5.0, 1.0]) * weight
    np.testing.assert_allclose(law.stroke_margin(), [0.03, 0.03, 0.05, 0.1, 0.0], atol=1e-12)
    plain = make_controller("DropTest", "force_tracking", config)
    plain.reset(5)
    plain._s_flat_force = law._s_flat_force.copy()
    assert plain.margin_slope == 0.0 and plain.stroke_margin() == 0.05


@pytest.mark.usefixtures("restore_agent_registry")
def test_a_controller_of_the_wider_v1_observation_runs_only_the_in_service_suites(tmp_path):
    # A DropTest-v1 policy reads nine channels; a v0 suite gives eight. It once crashed there (in training's
    # validation, agents.evaluate and agents.ship); the benchmark now leaves those runs out and says so.
    def wide(env_name, config, **calibration):
        controller = make_controller(env_name, "passive", config, **calibration)
        controller.obs_dim = 9
        return controller

    register_agent("wide", wide)
    result = benchmark.run(["DropTest"], ["agent:wide"], quick=True, out=tmp_path, plots=False, progress=False)
    in_service = [s.name for s in drop_bench.SUITES if s.env_id is not None]
    assert [r["suite"] for r in result["rows"]] == in_service
    assert result["skipped"] == [("DropTest", s.name, "agent:wide") for s in drop_bench.SUITES if s.env_id is None]
