"""Residual RL (agents.residual): base controller + bounded correction, in training and in the benchmark."""

import json

import numpy as np
import pytest

import gear_env  # noqa: F401  (registers the environments)

pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

import agents  # noqa: E402
from agents import train as agent_train  # noqa: E402
from agents.residual import ResidualController, ResidualVecEnv, make_base, residual_action, residual_spec  # noqa: E402
from baselines import benchmark  # noqa: E402
from baselines.controller import make_controller, rollout  # noqa: E402

DROP = "gear_env/DropTest-v0"
#: Short episodes on part of the Monte-Carlo spread (the training calibration differs from the nominal's).
FAST_KWARGS = {"max_episode_steps": 120, "sink_rate_range": [2.4384, 3.6576], "lift_ratio_range": [0.0, 1.0]}
SPEC = {"base": "force_tracking", "scale": 0.3, "features": True}


pytestmark = pytest.mark.usefixtures("one_torch_thread", "restore_agent_registry")


@pytest.fixture(scope="module")
def residual_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("residual_run")
    record = agent_train.train(
        DROP, "ppo", timesteps=1024, seed=0, n_envs=4, out=out, env_kwargs=FAST_KWARGS, residual=SPEC,
        hyperparams={"n_steps": 128, "batch_size": 128, "n_epochs": 2},
        eval_freq=0, checkpoint_freq=0, eval_size=4, eval_suites=["nominal"], progress=False, verbose=0,
    )  # fmt: skip
    return out, record


def _zero(obs):
    return np.zeros((len(obs), 1))


def _same_metrics(a, b):
    np.testing.assert_array_equal([list(m.values()) for m in a], [list(m.values()) for m in b])


def test_residual_action_is_bounded_and_clipped():
    base = np.array([[0.9], [-0.2], [-1.0]], dtype=np.float32)
    out = residual_action(base, np.array([[1.0], [5.0], [-0.5]]), 0.3)
    assert out.dtype == np.float32
    np.testing.assert_allclose(out[:, 0], [1.0, 0.1, -1.0], rtol=0, atol=1e-7)
    np.testing.assert_array_equal(residual_action(base, np.zeros((3, 1)), 0.3), base)
    with pytest.raises(ValueError):
        residual_spec("pid", 0.0)


def test_default_bases_are_controllers_of_every_registered_environment():
    from agents.residual import DEFAULT_BASE
    from baselines.controller import controller_names
    from gear_env.registry import ENVS

    assert set(DEFAULT_BASE) == set(ENVS)
    for env, base in DEFAULT_BASE.items():
        assert base in controller_names(env), (env, base)


@pytest.mark.parametrize(
    ("env", "base", "suites"),
    [("DropTest", "force_tracking", ("nominal", "far25_limit", "monte_carlo")), ("Retraction", "pid", ("nominal",))],
)
def test_zero_residual_reproduces_the_base_controller_exactly(env, base, suites):
    bench = benchmark.ENVS[env]
    for suite in (s for s in bench.suites if s.name in suites):
        calibration = bench.calibration(suite)
        n = suite.size(quick=True)
        expected, _ = rollout(bench.make_env(suite, n), make_controller(env, base, suite.config, **calibration),
                              seed=suite.seed)  # fmt: skip
        spec = residual_spec(base, 0.3)
        controller = ResidualController(make_base(env, spec, suite.config, **calibration), _zero, 0.3, "zero")
        got, _ = rollout(bench.make_env(suite, n), controller, seed=suite.seed)
        _same_metrics(expected, got)


def test_zero_residual_training_env_reproduces_the_base_controller():
    """The training wrapper (base reset per sub-env on autoreset) with zero corrections is the base controller."""
    n, steps = 3, 150
    kwargs = dict(FAST_KWARGS, max_episode_steps=60)
    venv = agent_train.make_vec_env(DROP, n, kwargs, record_metrics=True, residual=residual_spec(**SPEC))
    inner = venv.venv
    assert isinstance(inner, ResidualVecEnv) and venv.observation_space.shape == (8 + 4,)
    venv.seed(11)
    obs = venv.reset()
    config = inner.unwrapped.env.config
    reference = make_controller(
        "DropTest", "force_tracking", config, **agent_train.controller_calibration(DROP, kwargs, config)
    )
    reference.reset(n)
    for _ in range(steps):  # several autoresets per member
        expected = reference.act(obs[:, :8])
        np.testing.assert_array_equal(obs[:, 8], expected[:, 0])  # the base's action is observed (features)
        obs, _, dones, infos = venv.step(np.zeros((n, 1), dtype=np.float32))
        np.testing.assert_array_equal(np.array([i["base_action"] for i in infos]), expected)
        for i in np.flatnonzero(dones):
            assert infos[i]["terminal_observation"].shape == (12,)
        if dones.any():
            reference.reset_envs(dones)
    venv.close()


@pytest.mark.parametrize("base", ["metering_pin", "lqr_kalman"])
def test_in_service_training_corrects_the_base_the_benchmark_scores(base):
    """On DropTest-v1 the training env's base is the benchmark's in-service one, designed on the laboratory drop
    (``Suite.design_config``), not on the in-service plant: the policy learns to correct what it is scored with.
    A base made for the id on the in-service preset (as a user deploying on that env would) is the same one."""
    suite = next(s for s in benchmark.ENVS["DropTest"].suites if s.name == "in_service_nominal")
    assert suite.design is not suite.config
    env_id, n = suite.env_spec("DropTest").id, 2
    calibration = benchmark.ENVS["DropTest"].calibration(suite)
    venv = agent_train.make_vec_env(env_id, n, {"max_episode_steps": 40}, residual=residual_spec(base, 0.2))
    assert venv.venv.unwrapped.env.config == suite.config
    reference = make_controller("DropTest", base, suite.design, **calibration)
    deployed = make_base(env_id, residual_spec(base, 0.2), suite.config, **calibration)
    reference.reset(n)
    deployed.reset(n)
    venv.seed(3)
    obs = venv.reset()
    for _ in range(30):
        expected = reference.act(obs)
        np.testing.assert_array_equal(deployed.act(obs), expected)
        obs, _, _, infos = venv.step(np.zeros((n, 1), dtype=np.float32))
        np.testing.assert_array_equal(np.array([i["base_action"] for i in infos]), expected)
    venv.close()


def test_trained_residual_policy_records_and_reproduces_base_plus_correction(residual_run):
    from stable_baselines3.common.vec_env import VecNormalize

    out, record = residual_run
    saved = json.loads((out / "train.json").read_text())
    assert saved["residual"] == {"base": "force_tracking", "scale": 0.3, "base_kwargs": {}, "features": True}
    assert json.loads((out / "train.json").read_text())["residual"]["features"]
    assert record["residual"] == saved["residual"]
    policy = agents.load(out)
    assert policy.residual["base"] == "force_tracking"

    # Training side: the wrapper under the saved normalization, acting with the model's corrections.
    n, kwargs = 4, dict(FAST_KWARGS, max_episode_steps=80)
    venv = agent_train.make_vec_env(DROP, n, kwargs, residual=policy.residual)
    norm = VecNormalize.load(str(out / "vecnormalize.pkl"), venv)
    norm.training, norm.norm_reward = False, False
    config = venv.unwrapped.env.config
    controller = policy.controller(config, **agent_train.controller_calibration(DROP, kwargs, config))
    assert isinstance(controller, ResidualController) and controller.name == "agent:ppo"
    norm.seed(3)
    obs = norm.reset()
    raw = norm.get_original_obs()
    controller.reset(n)
    moved = 0.0
    for _ in range(200):
        correction, _ = policy.model.predict(obs, deterministic=True)
        deployed = controller.act(raw[:, :8])  # the benchmark's path: raw observations in, full action out
        obs, _, dones, infos = norm.step(correction)
        executed = residual_action(np.array([i["base_action"] for i in infos]), correction, 0.3)
        np.testing.assert_array_equal(deployed, executed)
        moved = max(moved, float(np.abs(executed - np.array([i["base_action"] for i in infos])).max()))
        raw = norm.get_original_obs()
        if dones.any():
            controller.reset_envs(dones)
    assert moved > 1e-4  # the correction is not trivially zero
    norm.close()


def test_residual_agent_runs_in_the_benchmark(residual_run, tmp_path):
    out, _ = residual_run
    (name,) = agents.register_agents([("res", out)])
    report = benchmark.run(["DropTest"], ["force_tracking", name], quick=True, out=tmp_path, plots=False,
                           progress=False)  # fmt: skip
    rows = {(r["suite"], r["controller"]): r for r in report["rows"]}
    assert rows[("nominal", name)]["num_drops"] == 1
    assert np.isfinite(rows[("monte_carlo", name)]["mean_peak_ground_force_W"])


def test_training_only_stroke_barrier_shapes_the_reward():
    kwargs = dict(FAST_KWARGS, max_episode_steps=300, sink_rate_range=[3.6576, 3.6576], lift_ratio_range=[0.0, 0.0])
    shaping = {"stroke_limit": 0.9, "stroke_weight": 0.5}
    plain = agent_train.make_vec_env(DROP, 2, kwargs, residual=residual_spec("force_tracking", 0.3))
    shaped = agent_train.make_vec_env(DROP, 2, kwargs, residual=residual_spec("force_tracking", 0.3, shaping=shaping))
    assert residual_spec("force_tracking", 0.3, shaping=shaping)["shaping"] == shaping
    for env in (plain, shaped):
        env.seed(4)
        env.reset()
    charged = 0.0
    for _ in range(300):
        action = np.full((2, 1), 0.5, dtype=np.float32)  # open: the stroke runs deep
        obs, r0, dones, infos = plain.step(action)
        _, r1, _, _ = shaped.step(action)
        final = np.array([i["terminal_observation"] if d else o for o, d, i in zip(obs, dones, infos, strict=True)])
        expected = 0.5 * np.maximum(final[:, 0] - 0.9, 0.0) / 0.1
        np.testing.assert_allclose(r0 - r1, expected, rtol=1e-5, atol=1e-6)
        charged += expected.sum()
    assert charged > 0
    with pytest.raises(ValueError):
        residual_spec("force_tracking", 0.3, shaping={"nope": 1})


def test_stroke_gate_turns_the_correction_off_near_the_stop():
    from agents.residual import stroke_gate

    gate = {"start": 0.9, "end": 0.95}
    obs = np.array([[0.5, 0.0], [0.925, 0.0], [0.96, 0.0]])
    factor = stroke_gate(obs, gate)
    np.testing.assert_allclose(factor[:, 0], [1.0, 0.5, 0.0])
    assert stroke_gate(obs, None) is None
    base = np.zeros((3, 1))
    np.testing.assert_allclose(residual_action(base, np.ones((3, 1)), 0.2, factor)[:, 0], [0.2, 0.1, 0.0], rtol=1e-6)
    assert residual_spec("force_tracking", 0.1, gate=gate)["gate"] == gate
    with pytest.raises(ValueError):
        residual_spec("force_tracking", 0.1, gate={"start": 0.95, "end": 0.9})
    # Training: the gated env steps as the ungated one does with the gated correction.
    kwargs = dict(FAST_KWARGS, max_episode_steps=300, sink_rate_range=[3.6576, 3.6576], lift_ratio_range=[0.0, 0.0])
    gated = agent_train.make_vec_env(DROP, 2, kwargs, residual=residual_spec("force_tracking", 0.5, gate=gate))
    plain = agent_train.make_vec_env(DROP, 2, kwargs, residual=residual_spec("force_tracking", 0.5))
    for env in (gated, plain):
        env.seed(3)
    obs_g, obs_p = gated.reset(), plain.reset()
    ones = np.ones((2, 1), dtype=np.float32)
    gated_steps = 0
    for _ in range(300):
        factor = stroke_gate(obs_p, gate)
        gated_steps += int((factor < 1).sum())
        obs_g, r_g, _, _ = gated.step(ones)
        obs_p, r_p, _, _ = plain.step((ones * factor).astype(np.float32))
        np.testing.assert_array_equal(obs_g, obs_p)
        np.testing.assert_array_equal(r_g, r_p)
    assert gated_steps > 0
    # Deployment: the benchmark controller applies the same gate (its policy sees the raw observation here).
    bench = benchmark.ENVS["DropTest"]
    suite = next(s for s in bench.suites if s.name == "nominal")
    calibration = bench.calibration(suite)
    spec = residual_spec("force_tracking", 0.5)
    runs = []
    for policy, g in ((lambda o: np.ones((len(o), 1)), gate), (lambda o: stroke_gate(o, gate), None)):
        controller = ResidualController(
            make_base("DropTest", spec, suite.config, **calibration), policy, 0.5, "g", gate=g
        )
        runs.append(rollout(bench.make_env(suite, 1), controller, seed=suite.seed)[0])
    _same_metrics(*runs)


@pytest.mark.parametrize("algo", ["sac", "td3", "ppo"])
def test_zero_init_starts_from_the_base_controller(algo, tmp_path):
    from agents.residual import zero_correction

    spec = residual_spec("force_tracking", 0.3, features=True, zero_init=True)
    assert spec["zero_init"] is True
    env = agent_train.make_vec_env(DROP, 2, FAST_KWARGS, residual=spec)
    model = agent_train.algo_class(algo)(
        "MlpPolicy", env, seed=0, device="cpu", **({"n_steps": 64} if algo == "ppo" else {})
    )
    zero_correction(model)
    obs = env.reset()
    action, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(action, np.zeros_like(action))


def test_action_and_time_shaping_terms():
    retraction = "gear_env/Retraction-v0"
    shaping = {"action_weight": 0.5, "time_limit": 0.2, "time_weight": 0.01}
    plain = agent_train.make_vec_env(retraction, 2, {}, residual=residual_spec("pid", 0.3))
    shaped = agent_train.make_vec_env(retraction, 2, {}, residual=residual_spec("pid", 0.3, shaping=shaping))
    for env in (plain, shaped):
        env.seed(1)
        env.reset()
    late = 0
    for _ in range(200):
        action = np.full((2, 1), 0.4, dtype=np.float32)
        obs, r0, dones, infos = plain.step(action)
        _, r1, _, _ = shaped.step(action)
        final = np.array([i["terminal_observation"] if d else o for o, d, i in zip(obs, dones, infos, strict=True)])
        expected = 0.5 * 0.16 + 0.01 * (final[:, 9] > 0.2)
        np.testing.assert_allclose(r0 - r1, expected, rtol=1e-5, atol=1e-6)
        late += int((final[:, 9] > 0.2).sum())
    assert late > 0


def test_base_difference_reward_is_zero_for_a_zero_correction_across_autoresets():
    """The twin runs the base on the agent's own scenarios: with no correction the two earn the same rewards."""
    kwargs = dict(FAST_KWARGS, max_episode_steps=1200)
    spec = residual_spec("force_tracking", 0.3, shaping={"base_difference": 1.0})
    env = agent_train.make_vec_env(DROP, 3, kwargs, residual=spec)
    env.seed(7)
    env.reset()
    settled = truncated = 0
    for _ in range(2500):
        _, rewards, dones, infos = env.step(np.zeros((3, 1), dtype=np.float32))
        np.testing.assert_array_equal(rewards, 0.0)
        for i in np.flatnonzero(dones):
            truncated += infos[i]["TimeLimit.truncated"]
            settled += not infos[i]["TimeLimit.truncated"]
    assert settled > 0 and truncated > 0  # both kinds of episode end restart the twin


def test_base_difference_reward_subtracts_the_base_alone_on_the_same_scenario():
    kwargs = dict(FAST_KWARGS, max_episode_steps=120)  # every episode truncated: the two plain envs stay aligned
    plain = agent_train.make_vec_env(DROP, 3, kwargs, residual=residual_spec("force_tracking", 0.3))
    base_only = agent_train.make_vec_env(DROP, 3, kwargs, residual=residual_spec("force_tracking", 0.3))
    shaping = {"base_difference": 0.75}
    shaped = agent_train.make_vec_env(DROP, 3, kwargs, residual=residual_spec("force_tracking", 0.3, shaping=shaping))
    for env in (plain, base_only, shaped):
        env.seed(2)
        env.reset()
    gained = 0.0
    for _ in range(400):
        action = np.full((3, 1), -0.6, dtype=np.float32)  # a smaller orifice: a different peak
        _, r_plain, _, _ = plain.step(action)
        _, r_base, _, _ = base_only.step(np.zeros((3, 1), dtype=np.float32))
        _, r_shaped, _, _ = shaped.step(action)
        np.testing.assert_allclose(r_shaped, r_plain - 0.75 * r_base, rtol=1e-6, atol=1e-7)
        gained += np.abs(r_plain - r_base).sum()
    assert gained > 0.1
    with pytest.raises(ValueError, match="BaseTwin"):
        ResidualVecEnv(plain.venv.venv, make_base("DropTest", SPEC, plain.venv.venv.env.config), 0.3, shaping=shaping)


MARGIN_KNOB = {"name": "margin", "low": 0.0, "high": 0.1}


def test_knob_sets_the_base_gain_and_its_midpoint_is_the_base():
    """With a knob the policy sets force_tracking's stroke margin: a zero correction is the base's 0.05 exactly,
    ±1 the knob's ends, each exactly the classical law built with that margin."""
    from baselines.drop_test import ForceTracking

    spec = residual_spec("force_tracking", 0.1, knob=MARGIN_KNOB)
    assert spec["knob"] == MARGIN_KNOB
    bench = benchmark.ENVS["DropTest"]
    suite = next(s for s in bench.suites if s.name == "monte_carlo")
    calibration, n = bench.calibration(suite), 16
    for value, margin in ((0.0, ForceTracking.margin), (1.0, 0.1), (-1.0, 0.0)):
        expected, _ = rollout(bench.make_env(suite, n), ForceTracking(suite.config, margin=margin, **calibration),
                              seed=suite.seed)  # fmt: skip
        base = make_base("DropTest", spec, suite.config, **calibration)
        controller = ResidualController(base, lambda o, v=value: np.full((len(o), 1), v), 0.1, "k", knob=spec["knob"])
        got, _ = rollout(bench.make_env(suite, n), controller, seed=suite.seed)
        _same_metrics(expected, got)
    with pytest.raises(ValueError, match="knob"):
        residual_spec("force_tracking", 0.1, knob={"name": "margin", "low": 0.1, "high": 0.0})
    with pytest.raises(ValueError, match="gate"):
        residual_spec("force_tracking", 0.1, knob=MARGIN_KNOB, gate={"start": 0.9, "end": 0.95})
    with pytest.raises(AttributeError, match="no gain"):
        bad = ResidualController(make_base("DropTest", spec, suite.config, **calibration), _zero, 0.1, "bad",
                                 knob={"name": "nope", "low": 0.0, "high": 1.0})  # fmt: skip
        bad.act(np.zeros((1, 8)))


@pytest.mark.parametrize("raw", [True, False])
def test_knob_training_env_acts_as_the_deployed_controller(raw):
    """The training wrapper and the benchmark controller give a knob policy the same observations (features of
    the base's state before it acts, and its last action; with ``raw`` the raw observation before them) and
    execute the same actions, across autoresets."""
    n, kwargs = 3, dict(FAST_KWARGS, max_episode_steps=60)
    spec = residual_spec("force_tracking", 0.1, features=True, knob=MARGIN_KNOB, raw=raw)
    assert spec.get("raw", True) is raw

    def policy(seen):  # depends on every feature (and on the stroke, when seen)
        f = seen[:, -4:]
        stroke = seen[:, :1] if raw else 0.0
        return np.tanh(3.0 * stroke - f[:, :1] + 2.0 * f[:, 1:2] + f[:, 2:3] - 0.3 * f[:, 3:4])

    venv = agent_train.make_vec_env(DROP, n, kwargs, record_metrics=True, residual=spec)
    assert venv.observation_space.shape == ((8 if raw else 0) + 4,)
    venv.seed(5)
    obs = venv.reset()
    config = venv.venv.unwrapped.env.config
    base = make_base("DropTest", spec, config, **agent_train.controller_calibration(DROP, kwargs, config))
    deployed = ResidualController(base, policy, 0.1, "knob", features=True, knob=spec["knob"], raw=raw)
    deployed.reset(n)
    moved = 0.0
    for _ in range(150):  # several autoresets per member
        raw_obs = venv.venv._raw_obs
        np.testing.assert_array_equal(obs, deployed._seen(raw_obs, deployed._s_last_action))
        action = deployed.act(raw_obs)
        obs, _, dones, infos = venv.step(policy(obs).astype(np.float32))
        np.testing.assert_array_equal(np.array([i["base_action"] for i in infos]), action)
        moved = max(moved, float(np.ptp(base.margin)))
        if dones.any():
            deployed.reset_envs(dones)
    assert moved > 0.01  # the margin differs between members: the policy's output is used
    venv.close()


def test_raw_false_needs_features():
    with pytest.raises(ValueError, match="raw=False"):
        residual_spec("force_tracking", 0.1, knob=MARGIN_KNOB, raw=False)


def test_a_policy_trained_on_other_base_features_is_refused_with_a_clear_error(residual_run):
    from gear_env import presets

    out, _ = residual_run
    policy = agents.load(out)
    policy.meta["residual"] = {**policy.residual, "features": False}  # the base gives 8 values, the policy sees 12
    config = presets.F15_DROP_TEST
    with pytest.raises(
        ValueError, match="observes 12 values, but force_tracking with features=False, raw=True gives 8"
    ):
        policy.controller(config, **agent_train.controller_calibration(DROP, FAST_KWARGS, config))


def test_predict_refuses_a_residual_policy_and_correction_is_the_networks_output(residual_run):
    out, _ = residual_run
    policy = agents.load(out)
    raw = np.random.default_rng(0).uniform(-1, 1, (3, 8)).astype(np.float32)
    # Once a shape error from NumPy (8 values normalized with 12 statistics): now what to do instead.
    with pytest.raises(ValueError, match=rf"{out.name} is a residual policy on the base controller 'force_tracking'"):
        policy.predict(raw)
    with pytest.raises(ValueError, match=r"observes 12 values \(the raw observation and the base's features\)"):
        policy(raw[0])
    seen = np.concatenate([raw, np.zeros((3, 4), dtype=np.float32)], axis=1)
    expected, _ = policy.model.predict(policy.normalize_obs(seen), deterministic=True)
    np.testing.assert_array_equal(policy.correction(seen), expected)


def test_a_controller_without_scales_gets_the_environments_calibration_of_its_config(residual_run):
    from gear_env import presets, registry

    out, _ = residual_run
    policy = agents.load(out)
    config = presets.F15_DROP_TEST  # its stroke rate is scaled by 3.05 m/s; the training's by 3.66 (FAST_KWARGS)
    explicit = policy.controller(config, scales=registry.spec("DropTest").observation_scales(config))
    (name,) = agents.register_agents([("res", out)])
    for default in (
        policy.controller(config),
        policy.controller(config, scales=None),
        make_controller("DropTest", name, config),
    ):
        assert default.adapt is not None  # once None: the observations left in the training calibration
        np.testing.assert_array_equal(default.adapt.factor, explicit.adapt.factor)
        assert default.base.scales == explicit.base.scales
