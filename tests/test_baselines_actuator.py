"""The Actuator baselines: interface, designs, the simple-model design failing on the compressible plant."""

import json
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("control")
pytest.importorskip("tqdm")

from test_baselines_results import check_committed_leaderboard  # noqa: E402

from baselines import actuator as ax  # noqa: E402
from baselines import benchmark  # noqa: E402
from baselines.controller import CONTROLLERS, make_controller, rollout  # noqa: E402
from gear_env import presets  # noqa: E402
from gear_env.envs.actuator import ActuatorVectorEnv, observation_scales  # noqa: E402

NAMES = ("pid", "lqr", "pid_simple_design", "lqr_simple_design")


def config(model):
    base = presets.PAPER_ACTUATOR_TEST
    return replace(base, actuator=replace(base.actuator, model=model))


def rms(name, model, reference):
    cfg = config(model)
    env = ActuatorVectorEnv(1, cfg, reference=reference, record_metrics=True)
    metrics, _ = rollout(env, make_controller("Actuator", name, cfg), seed=0)
    return metrics[0]["rms_error"]


def test_registry():
    assert set(NAMES) <= set(CONTROLLERS["Actuator"])


def test_the_old_observation_scales_is_a_deprecated_alias_of_the_envs():
    cfg = config("compressible")
    with pytest.deprecated_call(match="gear_env.envs.actuator.observation_scales"):
        assert ax.observation_scales(cfg, 0.1) == observation_scales(cfg, 0.1)
    assert make_controller("Actuator", "pid", cfg).scales == observation_scales(cfg)


@pytest.mark.parametrize("model", ("simple", "compressible"))
@pytest.mark.parametrize("name", NAMES)
def test_single_and_batched_give_the_same_actions(name, model):
    n = 2
    cfg = config(model)
    env = ActuatorVectorEnv(n, cfg, reference="paper", amplitude_range=(0.05, 0.1), record_metrics=False)
    obs, _ = env.reset(seed=3)
    batched = make_controller("Actuator", name, cfg, scales=observation_scales(cfg, 0.1))
    singles = [make_controller("Actuator", name, cfg, scales=observation_scales(cfg, 0.1)) for _ in range(n)]
    batched.reset(n)
    for _ in range(200):
        actions = batched.act(obs)
        assert actions.shape == (n, 1) and np.all(np.isfinite(actions))
        for i, single in enumerate(singles):
            np.testing.assert_allclose(single.act(obs[i]), actions[i], rtol=0, atol=1e-6)
        obs, *_ = env.step(actions)
        assert np.all(np.isfinite(obs))


def test_designs():
    cfg = presets.PAPER_ACTUATOR_TEST
    simple = ax.pid_design(cfg, "simple")
    assert simple["margins"]["simple"]["phase_margin"] > 60.0
    # The simple-model PID is unstable on the compressible plant (a closed-loop pole outside the unit circle).
    assert simple["margins"]["compressible"]["max_pole"] > 1.0
    own = ax.pid_design(cfg, "compressible")
    assert own["margins"]["compressible"]["max_pole"] < 1.0
    for model in ("simple", "compressible"):
        assert np.abs(ax.lqr_design(cfg, model)["poles"]).max() < 1.0


@pytest.mark.parametrize("law", ("pid", "lqr"))
def test_simple_design_fails_on_the_compressible_plant(law):
    own = rms(law, "compressible", "paper")
    simple = rms(law + "_simple_design", "compressible", "paper")
    # Measured when written: pid 19.5 mm vs 56.9 mm, lqr 1.7 mm vs 58.1 mm.
    assert simple > 2.5 * own and simple > 0.05
    # ... while on the simple plant the simple-model design tracks the paper's stroke.
    assert rms(law + "_simple_design", "simple", "paper") < 1e-4


def test_compressible_lqr_tracks_the_paper_stroke():
    assert rms("lqr", "compressible", "paper") < 0.0025
    assert rms("lqr", "compressible", "step") < rms("lqr_simple_design", "compressible", "step") / 2.0


@pytest.mark.usefixtures("restore_agent_registry")
def test_benchmark_quick_writes_the_schema(tmp_path):
    assert benchmark.main(["--quick", "--env", "Actuator", "--out", str(tmp_path), "--no-plots"]) == 0
    rows = json.loads((tmp_path / "results.json").read_text())
    assert {r["suite"] for r in rows} == {"paper", "step", "paper_simple", "step_simple"}
    for row in rows:
        assert {"env", "suite", "controller", "rms_error"} <= set(row) and row["env"] == "Actuator"
        assert np.isfinite(row["rms_error"])
    # The committed docs/results/Actuator.md is what this code writes (every suite has its full size).
    check_committed_leaderboard("Actuator", tmp_path)


def test_a_minimal_controller_as_the_docs_describe_it_is_ranked(tmp_path):
    """A subclass with only ``_act`` (the benchmark calls its factory with ``scales=``): the base takes the
    calibration, ``self.scales``, by default the environment's of the config."""
    from baselines.controller import Controller, register

    @register("Actuator")
    class ProportionalGain(Controller):
        name, env_name, obs_dim = "test_p_gain", "Actuator", 10

        def _act(self, obs):
            return 3.0 * obs[:, :1]

    try:
        cfg = config("compressible")
        assert ProportionalGain(cfg).scales == observation_scales(cfg)
        result = benchmark.run(["Actuator"], ["test_p_gain"], quick=True, out=tmp_path, plots=False, progress=False)
        assert {row["controller"] for row in result["rows"]} == {"test_p_gain"}
    finally:
        del CONTROLLERS["Actuator"]["test_p_gain"]


def test_register_refuses_an_unknown_environment_and_a_taken_name():
    from baselines.controller import Controller, register

    with pytest.raises(
        ValueError, match=r"env_name must be one of \['Actuator', 'DropTest', 'Retraction'\].*'DropTest-v1'"
    ):
        register("DropTest-v1")
    # The built-in "pid" is loaded first, so a user's is refused rather than replaced by it when it loads.
    with pytest.raises(ValueError, match="controller 'pid' of 'Actuator' is registered already"):
        register("Actuator")(type("MyPID", (Controller,), {"name": "pid", "env_name": "Actuator"}))
    assert CONTROLLERS["Actuator"]["pid"] is ax.ActuatorPID


def test_a_controller_defined_again_replaces_itself():
    # A notebook cell run twice, or a reloaded module: the same module and qualified name.
    from baselines.controller import Controller, register

    def define():
        @register("Actuator")
        class Again(Controller):
            name, env_name = "test_again", "Actuator"

        return Again

    try:
        first, second = define(), define()
        assert first is not second and CONTROLLERS["Actuator"]["test_again"] is second
    finally:
        del CONTROLLERS["Actuator"]["test_again"]
