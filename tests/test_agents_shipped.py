"""The shipped policies (agents/policies/<Env>_<algo>/) load and meet the issue's targets on the benchmark.

Targets (issue 5), checked with the benchmark's own functions (:func:`baselines.benchmark.run`,
:func:`baselines.targets.agent_targets`): DropTest nominal at least 15 % below the best fixed orifice
without bottoming; Monte-Carlo mean at least 20 % below it, no more bottoming, below the best
semi-active controller, on the full 1,000-drop suite the README reports (the shipped DropTest policy passes
it by 0.08 %, within the spread of a 64-drop sample); Retraction force-path RMS error below the PID's with a
peak actuator force no higher, on every suite.  Every suite runs at its full size, as the README's figures do,
and its figures must also match the ones recorded at shipping (``train.json``, written by
``python -m agents.ship``), within the measured cross-CPU spread (``tolerances.py``).
"""

import json

import gymnasium as gym
import numpy as np
import pytest
from tolerances import RECORDED_RTOL

pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

import agents  # noqa: E402
from agents.drift import differences  # noqa: E402
from agents.ship import check  # noqa: E402
from baselines.benchmark import ENVS  # noqa: E402
from baselines.controller import AGENT_PREFIX, make_controller, rollout  # noqa: E402
from gear_env import registry  # noqa: E402

SHIPPED = {p.name: p for p in agents.shipped_policies()}


pytestmark = pytest.mark.usefixtures("one_torch_thread", "restore_agent_registry")


def test_shipped_policies_are_small_and_documented():
    # The list is explicit so that a policy lost from agents/policies/ fails here rather than leaving no test.
    assert set(SHIPPED) == {"DropTest_sac", "Retraction_td3"}
    for name, path in SHIPPED.items():
        size = sum(f.stat().st_size for f in path.iterdir() if f.is_file())
        assert size < 500_000, f"{name}: {size} bytes"
        meta = json.loads((path / "train.json").read_text())
        assert meta["residual"]["base"] and 0 < meta["residual"]["scale"] <= 1
        # The training budget (20 minutes a seed on the shipping machine) as its record says: a record, not a timing.
        assert meta["wall_time_s"] < 20 * 60, f"{name}: trained in {meta['wall_time_s']:.0f} s"
        # The README's reproduction recipe: the recorded command, with the recorded seed and requested steps (a run
        # ends on a whole rollout, so it may take a few more: DropTest's 160,000 end at 165,600).
        assert meta["command"].startswith("python -m agents.train") and f"--seed {meta['seed']} " in meta["command"]
        assert f"--timesteps {meta['timesteps']} " in meta["command"]
        run_steps = meta.get("run_num_timesteps") or meta["num_timesteps"]  # the whole run's, for a best/ model
        assert meta["timesteps"] <= run_steps and meta["num_timesteps"] <= run_steps


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_policy_meets_its_targets(name, tmp_path):
    # The targets are the laboratory plant's (-v0 suites); DropTest's span its suites anyway.
    every_suite = [suite.name for suite in ENVS["Retraction"].suites if suite.env_id is None]
    env = json.loads((SHIPPED[name] / "train.json").read_text())["env_name"]
    suites = every_suite if env == "Retraction" else None  # DropTest's targets all count: it takes no suites
    # Full size: DropTest's thin pass is checked where it was measured (1,000 drops, about 40 s), and the
    # Retraction's 256-retraction Monte-Carlo figures, the farthest from their record, are compared (about 20 s).
    result = check(name, suites=suites, quick=False, out=tmp_path)  # benchmark.run + the agents' targets
    assert result["targets"], result["rows"]
    failed = [f"{t.target}: {t.detail}" for t in result["targets"] if not t.holds]
    assert not failed, failed
    # The suites are the benchmark's own (seeded): at full size, the figures recorded when shipped come back.
    recorded = result["policy"].meta["benchmark"]
    laboratory = [s.name for s in ENVS[env].suites if s.env_id is None]
    assert "nominal" in laboratory and "monte_carlo" in laboratory
    # Recorded on another run, maybe another CPU: the measured cross-CPU spread, not round-off (tolerances.py).
    for difference, suite, key, now, then in differences(result["figures"], recorded, laboratory):
        assert difference <= RECORDED_RTOL[env], f"{suite}: {key} {now!r} now, {then!r} recorded"
    if env == "DropTest":  # the ratio to the ideal peak force is reported on every suite
        assert all(np.isfinite(f["mean_ideal_ratio"]) for f in result["figures"].values())


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_a_shipped_policy_acts_on_raw_observations_through_its_controller(name):
    """``predict`` refuses a residual policy, saying what to use; that, the docs' recipe (``docs/agents/index.md``:
    ``policy.controller(config).act(obs)`` on a single env), gives the nominal figures recorded at shipping."""
    policy = agents.load(name)
    env = gym.make(policy.env_id)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"{name} is a residual policy .*policy\.controller\(config\)\.act\(obs\)"):
        policy.predict(obs)
    controller = policy.controller(registry.spec(policy.env_id).default_config)
    controller.reset(1)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(controller.act(obs))
        done = terminated or truncated
    env.close()
    bench = ENVS[policy.env_name]
    nominal = next(suite for suite in bench.suites if suite.name == "nominal")
    summary, recorded = bench.summarize([info["metrics"]], nominal), policy.meta["benchmark"]
    figures = {"nominal": {key: summary[key] for key in recorded["nominal"]}}  # the figures shipping records
    for difference, suite, key, now, then in differences(figures, recorded, ["nominal"]):
        assert difference <= RECORDED_RTOL[policy.env_name], f"{suite}: {key} {now!r} now, {then!r} recorded"


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_an_agent_controller_without_scales_is_calibrated_as_the_benchmark_calibrates_its_config(name):
    # DropTest_sac was trained over the Monte-Carlo sink rates (another stroke-rate scale than the nominal's): with
    # no scales its observations were once left in the training calibration (2.38417 W, not the benchmark's 2.38313).
    policy = agents.load(name)
    bench = ENVS[policy.env_name]
    nominal = next(suite for suite in bench.suites if suite.name == "nominal")
    (agent,) = agents.register_agents([(policy.algo, policy)])
    assert agent == AGENT_PREFIX + policy.algo
    runs = [
        make_controller(bench.name, agent, nominal.design, **bench.calibration(nominal)),  # the benchmark's
        make_controller(bench.name, agent, nominal.design),
        policy.controller(nominal.design),
    ]
    metrics = [rollout(bench.make_env(nominal, 1), controller)[0] for controller in runs]
    for other in metrics[1:]:
        assert other == metrics[0]
