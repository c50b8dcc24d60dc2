"""The RL agents' infrastructure: YAML hyperparameters, training, save/load, validation, evaluation, rl-zoo3."""

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import gear_env  # noqa: F401  (registers the environments)

pytest.importorskip("stable_baselines3")
yaml = pytest.importorskip("yaml")
torch = pytest.importorskip("torch")

import agents  # noqa: E402
from agents import train as agent_train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DROP = "gear_env/DropTest-v0"
#: Short episodes and a sink-rate spread (so the training calibration differs from the nominal suite's).
FAST_KWARGS = {"max_episode_steps": 100, "sink_rate_range": [2.4384, 3.6576], "lift_ratio_range": [0.0, 1.0]}
#: Validation on the nominal drop and a 4-drop Monte-Carlo batch only.
FAST_EVAL = {"eval_size": 4, "eval_suites": ["nominal", "monte_carlo"], "progress": False, "verbose": 0}
SMALL = {
    "ppo": {"n_steps": 128, "batch_size": 128, "n_epochs": 2},
    "sac": {"learning_starts": 400, "buffer_size": 5000, "batch_size": 64},
    "td3": {"learning_starts": 400, "buffer_size": 5000, "batch_size": 64},
}


pytestmark = pytest.mark.usefixtures("one_torch_thread", "restore_agent_registry")


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo_run")
    record = agent_train.train(
        DROP, "ppo", timesteps=2048, seed=0, n_envs=4, out=out, hyperparams=SMALL["ppo"], env_kwargs=FAST_KWARGS,
        eval_freq=1024, checkpoint_freq=1024, **FAST_EVAL,
    )  # fmt: skip
    return out, record


def _raw_observations(num_envs=4, steps=30, seed=5):
    env = gym.make_vec(DROP, num_envs=num_envs, sink_rate_range=(2.4, 3.6))
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        obs, *_ = env.step(np.full((num_envs, 1), 0.2, dtype=np.float32))
    env.close()
    return obs


# Hyperparameter files ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("algo", agents.ALGOS)
def test_yaml_covers_every_registered_id_with_valid_keys(algo):
    table = yaml.safe_load(agent_train.hyperparams_file(algo).read_text())
    ids = [env_id for env_id in gym.registry if env_id.startswith("gear_env/")]
    assert DROP in ids
    assert set(ids) <= set(table), f"{algo}.yml misses {set(ids) - set(table)}"
    cls = agents.algo_class(algo)
    accepted = set(inspect.signature(cls.__init__).parameters)
    for env_id in ids:
        entry = table[env_id]
        assert {"n_timesteps", "policy", "gamma", "normalize"} <= set(entry)
        setup = agent_train.prepare(env_id, algo, entry)
        assert set(setup.model_kwargs) <= accepted, set(setup.model_kwargs) - accepted
        assert setup.normalize is not None and setup.normalize["gamma"] == entry["gamma"]
        assert setup.n_envs >= 1 and setup.n_timesteps > 0
    assert table[DROP]["gamma"] >= 0.999


RESIDUAL_FILES = sorted(agent_train.HYPERPARAMS_DIR.glob("residual_*.yml"))
RESIDUAL_FILES += sorted(agent_train.HYPERPARAMS_DIR.glob("in_service_*.yml"))


@pytest.mark.parametrize("path", RESIDUAL_FILES, ids=lambda p: p.stem)
def test_residual_yaml_entries_are_valid_for_their_algorithm(path):
    """The residual files (this trainer's, not rl-zoo3's: their ``residual`` and ``member_seeds`` keys) prepare into
    keyword arguments their algorithm accepts, a valid residual spec and a member seeding SB3VecEnv knows."""
    from agents.vec_env import MEMBER_SEEDS

    algo = next(a for a in agents.ALGOS if a in path.stem.split("_"))
    accepted = set(inspect.signature(agents.algo_class(algo).__init__).parameters)
    for env_id, entry in yaml.safe_load(path.read_text()).items():
        setup = agent_train.prepare(env_id, algo, entry)  # builds the spec with agents.residual.residual_spec
        assert set(setup.model_kwargs) <= accepted, set(setup.model_kwargs) - accepted
        assert setup.residual and setup.residual["base"], env_id
        assert setup.member_seeds in MEMBER_SEEDS and setup.member_seeds == entry.get("member_seeds", "sb3")


# Training ---------------------------------------------------------------------------------------------------


def test_ppo_training_writes_model_normalization_and_record(ppo_run):
    out, record = ppo_run
    for name in ("model.zip", "vecnormalize.pkl", "train.json", "best/model.zip", "best/vecnormalize.pkl"):
        assert (out / name).exists(), name
    assert list((out / "checkpoints").glob("model_*_steps.zip"))
    saved = json.loads((out / "train.json").read_text())
    assert saved["algo"] == "ppo" and saved["env_id"] == DROP and saved["seed"] == 0
    assert saved["member_seeds"] == "sb3"  # SB3's seed + i, the default
    assert saved["num_timesteps"] == 2048 and saved["wall_time_s"] > 0 and saved["env_steps_per_s"] > 0
    assert saved["calibration"]["scales"]["stroke_rate"] > 0
    final = saved["validation"]["final"]["suites"]
    assert set(final) == {"nominal", "monte_carlo"}
    for key in ("mean_peak_ground_force_W", "mean_ideal_ratio", "mean_efficiency", "bottoming_rate", "mean_return"):
        assert np.isfinite(final["monte_carlo"][key]), key
    assert final["monte_carlo"]["num_drops"] == 4
    history = saved["validation"]["history"]
    assert [h["timesteps"] for h in history] == [1024, 2048]
    assert saved["select"] == "targets"
    for h in history:  # the DropTest targets, nominal and Monte-Carlo, checked on the validation set
        assert len(h["targets"]) == 2 and h["targets_met"] == sum(t["holds"] for t in h["targets"])
    best = max(history, key=lambda h: (h["targets_met"], h["score"]))
    assert saved["validation"]["best"]["timesteps"] == best["timesteps"]
    assert record["validation"]["final"]["score"] == saved["validation"]["final"]["score"]


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_training_smoke(algo, tmp_path):
    record = agent_train.train(
        DROP, algo, timesteps=1200, seed=1, n_envs=4, out=tmp_path, hyperparams=SMALL[algo], env_kwargs=FAST_KWARGS,
        eval_freq=0, checkpoint_freq=0, **dict(FAST_EVAL, eval_suites=["nominal"]),
    )  # fmt: skip
    assert record["num_timesteps"] == 1200
    assert (tmp_path / "model.zip").exists() and (tmp_path / "vecnormalize.pkl").exists()
    policy = agents.load(tmp_path)
    assert policy.algo == algo
    action, _ = policy.predict(_raw_observations())
    assert action.shape == (4, 1) and np.all(np.abs(action) <= 1)
    _assert_exported_policy_acts_as_the_model(tmp_path, tmp_path / "shipped")


def test_training_is_reproducible_with_a_seed(tmp_path):
    def run(out):
        agent_train.train(
            DROP, "ppo", timesteps=512, seed=3, n_envs=4, out=out, hyperparams=SMALL["ppo"], env_kwargs=FAST_KWARGS,
            eval_freq=0, checkpoint_freq=0, **dict(FAST_EVAL, eval_suites=["nominal"]),
        )  # fmt: skip
        return agents.load(out)

    a, b = run(tmp_path / "a"), run(tmp_path / "b")
    for x, y in zip(a.model.policy.parameters(), b.model.policy.parameters(), strict=True):
        torch.testing.assert_close(x, y, rtol=0, atol=0)
    np.testing.assert_array_equal(a.obs_mean, b.obs_mean)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("env_id", "NoSuchEnv"),
        ("algo", "a2c"),
        ("timesteps", -1),
        ("timesteps", 0),
        ("timesteps", 1.5),
        ("seed", -3),
        ("n_envs", 0),
        ("eval_freq", -1),
        ("eval_size", 0),
        ("eval_suites", ()),
        ("select", "best"),
        ("checkpoint_freq", -5),
        ("verbose", -1),
        ("torch_threads", -2),
        ("hyperparams", ["n_steps", 128]),
        ("residual", {"base": "pid", "scale": 0.0}),
        ("residual", {"base": "pid", "scale": 0.3, "colour": "red"}),
    ],
)
def test_train_config_refuses_bad_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=rf"TrainConfig\.{field}\b") as error:
        agent_train.TrainConfig(**{field: value})
    assert repr(value) in str(error.value)


def test_train_config_normalizes_is_frozen_and_is_what_the_command_line_builds():
    import dataclasses

    config = agent_train.TrainConfig("DropTest", "PPO", timesteps=2048, eval_suites="nominal,monte_carlo")
    assert config.env_id == DROP and config.algo == "ppo" and config.eval_suites == ("nominal", "monte_carlo")
    assert config.out_dir == Path("runs/DropTest_ppo_s0") and config.env_name == "DropTest"
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.seed = 1
    with pytest.raises(ValueError, match="TrainConfig.seed"):
        dataclasses.replace(config, seed=-1)  # a variant is validated again
    args = agent_train.parser().parse_args(
        ["--env", "DropTest", "--timesteps", "2048", "--seed", "2", "--hyperparams", "n_steps:128",
         "--env-kwargs", "max_episode_steps:100", "--eval-suites", "nominal", "--tensorboard", "--no-progress",
         "--residual", "force_tracking", "--torch-threads", "0"]
    )  # fmt: skip
    assert agent_train.config_from_args(args, "cmd") == agent_train.TrainConfig(
        DROP, "ppo", timesteps=2048, seed=2, out="runs/DropTest_ppo_s2", tensorboard="runs/DropTest_ppo_s2/tb",
        hyperparams={"n_steps": 128}, env_kwargs={"max_episode_steps": 100}, eval_suites=("nominal",),
        progress=False, torch_threads=None, command="cmd", residual={"base": "force_tracking", "scale": 0.3},
    )  # fmt: skip
    defaults = agent_train.config_from_args(agent_train.parser().parse_args([]))
    assert defaults == agent_train.TrainConfig(out="runs/DropTest_ppo_s0", hyperparams={})


def test_residual_scale_rescales_the_yamls_residual_and_needs_one(capsys):
    conf = ROOT / "agents/hyperparams/residual_ppo.yml"
    raw = agent_train.load_hyperparams(DROP, "ppo", conf)
    configured = agent_train.prepare(DROP, "ppo", raw).residual
    assert configured["scale"] == 0.1 and configured["features"]
    args = agent_train.parser().parse_args(["--conf-file", str(conf), "--residual-scale", "0.05"])
    config = agent_train.config_from_args(args)
    # The YAML's residual with the scale given, not the YAML's scale under a command line that says 0.05.
    trained = agent_train.prepare(DROP, "ppo", dict(raw, residual=config.residual)).residual
    assert trained == dict(configured, scale=0.05)
    # Nothing to rescale in the plain ppo.yml: a usage error, not an ignored option.
    with pytest.raises(SystemExit) as exit_info:
        agent_train.main(["--residual-scale", "0.1"])
    assert exit_info.value.code == 2
    assert "--residual-scale 0.1" in capsys.readouterr().err


# Save / load ------------------------------------------------------------------------------------------------


def test_loaded_policy_matches_sb3_with_its_normalization(ppo_run):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    out, _ = ppo_run
    policy = agents.load(out)
    assert policy.algo == "ppo" and policy.env_id == DROP and policy.obs_mean is not None
    assert np.abs(policy.obs_mean).max() > 0.01  # the statistics are learned, not the identity
    venv = agent_train.make_vec_env(DROP, 4, {"max_episode_steps": 10})
    reference = VecNormalize.load(str(out / "vecnormalize.pkl"), venv)
    reference.training = False
    model = PPO.load(out / "model.zip", device="cpu")
    raw = _raw_observations()
    expected, _ = model.predict(reference.normalize_obs(raw), deterministic=True)
    actions, state = policy.predict(raw, deterministic=True)
    assert state is None
    np.testing.assert_array_equal(actions, expected)
    np.testing.assert_allclose(policy(raw[0]), expected[0], atol=1e-6)  # one observation (BLAS rounding aside)
    venv.close()
    # The best model loads from its own directory, by the same code.
    assert agents.load(out / "best").predict(raw)[0].shape == (4, 1)


def test_checkpoint_loads_with_its_own_normalization(ppo_run, tmp_path):
    import pickle
    import shutil

    out, _ = ppo_run
    checkpoint = out / "checkpoints" / "model_1024_steps.zip"
    stats = out / "checkpoints" / "model_vecnormalize_1024_steps.pkl"  # SB3's CheckpointCallback's name
    with open(stats, "rb") as handle:
        expected = pickle.load(handle).obs_rms.mean
    policy = agents.load(checkpoint)
    np.testing.assert_array_equal(policy.obs_mean, expected)
    assert not np.array_equal(policy.obs_mean, agents.load(out).obs_mean)  # not the run's final statistics
    # A normalized run's checkpoint without its statistics is refused, not loaded acting on raw observations.
    bare = tmp_path / "run"
    (bare / "checkpoints").mkdir(parents=True)
    shutil.copy(out / "train.json", bare / "train.json")
    shutil.copy(checkpoint, bare / "checkpoints" / checkpoint.name)
    with pytest.raises(FileNotFoundError, match="normalize="):
        agents.load(bare / "checkpoints" / checkpoint.name)


def _assert_exported_policy_acts_as_the_model(run: Path, dest: Path):
    """``policy.pt`` (agents.export) in a policy directory: smaller than ``model.zip``, the same actions."""
    import shutil

    from agents.export import POLICY_FILE, TRAINING_ONLY, export_policy

    full = agents.load(run)
    dest.mkdir()
    export_policy(full.model, dest / POLICY_FILE)
    for name in ("vecnormalize.pkl", "train.json"):
        shutil.copy(run / name, dest / name)
    small = agents.load(dest)
    assert small.algo == full.algo and small.env_id == full.env_id
    saved = torch.load(dest / POLICY_FILE, weights_only=False)["state"]
    assert saved and not any(k.startswith(TRAINING_ONLY) for k in saved)
    if full.algo != "ppo":  # the critics stay behind
        assert (dest / POLICY_FILE).stat().st_size < 0.5 * (run / "model.zip").stat().st_size
    raw = _raw_observations()
    np.testing.assert_array_equal(small.predict(raw)[0], full.predict(raw)[0])
    assert agents.load(dest / POLICY_FILE).algo == full.algo  # the file alone, train.json beside it
    alone = dest / "bare" / "policy"  # no train.json here nor in its parent
    alone.mkdir(parents=True)
    shutil.copy(dest / POLICY_FILE, alone / POLICY_FILE)
    with pytest.raises(ValueError, match="no train.json"):
        agents.load(alone, env_id=full.env_id)


def test_exported_ppo_policy_acts_as_the_model(ppo_run, tmp_path):
    _assert_exported_policy_acts_as_the_model(ppo_run[0], tmp_path / "shipped")


def test_export_refuses_foreign_classes(tmp_path):
    from agents.export import export_policy, load_policy

    class NotSB3:
        policy = torch.nn.Linear(2, 1)

    with pytest.raises(TypeError, match="not a Stable-Baselines3 policy"):
        export_policy(NotSB3(), tmp_path / "policy.pt")
    torch.save({"class": "os:system", "data": {}, "state": {}}, tmp_path / "policy.pt")
    with pytest.raises(ValueError, match="not a Stable-Baselines3 policy class"):
        load_policy(tmp_path / "policy.pt")


def test_registered_agent_is_a_benchmark_controller(ppo_run):
    from baselines import benchmark
    from baselines.controller import AGENT_LOADERS, make_controller

    out, _ = ppo_run
    names = agents.register_agents([("smoke", out)])
    assert names == ["agent:smoke"] and "DropTest" in AGENT_LOADERS["smoke"].env_names
    suite = next(s for s in benchmark.DROP_SUITES if s.name == "nominal")
    calibration = benchmark.ENVS["DropTest"].calibration(suite)
    controller = make_controller("DropTest", "agent:smoke", suite.config, **calibration)
    assert controller.name == "agent:smoke" and controller.obs_dim == 8
    raw = _raw_observations()
    assert controller.act(raw).shape == (4, 1) and controller.act(raw[0]).shape == (1,)
    # Trained on sink rates up to 3.66 m/s, tested on the 3.05 m/s nominal: the stroke-rate entry is rescaled.
    adapt = agents.observation_adapter("DropTest", agents.load(out).calibration, calibration)
    assert adapt is not None and adapt.factor[1] < 1.0 and adapt.factor[0] == 1.0


# Evaluation -------------------------------------------------------------------------------------------------


def test_validation_is_deterministic(ppo_run):
    out, _ = ppo_run
    policy = agents.load(out)
    validation = agent_train.Validation(DROP, size=4, suites=["nominal", "monte_carlo"])
    first, second = validation.run(policy), validation.run(policy)
    assert first == second
    other = agent_train.Validation(DROP, size=4, suites=["monte_carlo"], seed_offset=7).run(policy)
    assert other["suites"]["monte_carlo"] != first["suites"]["monte_carlo"]


class _Classical:
    """A stand-in policy for :class:`agents.train.Validation`: a classical controller under the policy's interface."""

    def __init__(self, name):
        self.name = name

    def controller(self, config, name=None, **calibration):
        from baselines.controller import make_controller

        return make_controller("DropTest", self.name, config, **calibration)


def test_validation_ranks_by_the_targets_met_before_the_return():
    """force_tracking meets the nominal target (15.8 % below passive) but is not below itself on the Monte-Carlo
    suite; passive meets neither. ``select="targets"`` ranks them so whatever their returns."""
    validation = agent_train.Validation(DROP, size=8, suites=["nominal", "monte_carlo"])
    tracking, passive = validation.run(_Classical("force_tracking")), validation.run(_Classical("passive"))
    assert [t["holds"] for t in tracking["targets"]] == [True, False]
    assert "force_tracking" in tracking["targets"][1]["detail"]
    assert passive["targets_met"] == 0 and tracking["targets_met"] == 1
    worse_return = dict(tracking, score=passive["score"] - 1.0)
    assert validation.rank(worse_return) > validation.rank(passive)
    by_return = agent_train.Validation(DROP, size=8, suites=["nominal"], select="return")
    assert by_return.rank(worse_return) < by_return.rank(passive)
    with pytest.raises(ValueError, match="select"):
        agent_train.Validation(DROP, select="best")
    # A misspelt suite is an error, not a smaller validation set; a name is not matched by its letters.
    for suites in (["nominal", "nope"], "nomin", []):
        with pytest.raises(ValueError, match="no validation suites"):
            agent_train.Validation(DROP, suites=suites)
    assert [s.name for s in agent_train.Validation(DROP, suites="nominal").suites] == ["nominal"]
    # A DropTest-v1 policy reads nine channels: by default it validates on the in-service suites, and a v0 suite
    # (eight) is refused by name rather than failing at the end of training.
    in_service = agent_train.Validation("gear_env/DropTest-v1")
    assert in_service.suites and all(s.name.startswith("in_service_") for s in in_service.suites)
    with pytest.raises(ValueError, match=r"no validation suites \['nominal'\] for gear_env/DropTest-v1"):
        agent_train.Validation("gear_env/DropTest-v1", suites=["nominal"])
    with pytest.raises(ValueError, match="size must be a positive integer"):
        agent_train.Validation(DROP, size=-3)


def test_evaluate_ranks_agents_with_the_baselines(ppo_run, tmp_path, capsys):
    from agents import evaluate

    out, _ = ppo_run
    assert evaluate.main(["--agent", f"mine={out}", "--quick", "--baselines", "passive", "--out", str(tmp_path),
                          "--no-plots", "--no-progress"]) == 0  # fmt: skip
    rows = json.loads((tmp_path / "results.json").read_text())
    suites = {r["suite"] for r in rows}
    assert {r["controller"] for r in rows} == {"passive", "agent:mine"}
    assert len(rows) == 2 * len(suites) and "monte_carlo" in suites
    targets = json.loads((tmp_path / "agent_targets.json").read_text())
    # The agent's two -v0 targets, and the in-service contest's agent target (it names the best agent).
    assert [t["controller"] for t in targets] == ["agent:mine"] * 3
    assert sum(t["target"].startswith("agent:mine") for t in targets) == 2
    assert any(t["suite"] == "in_service_monte_carlo" and "best agent" in t["target"] for t in targets)
    assert "agent:mine" in capsys.readouterr().out


# Packaging and rl-zoo3 --------------------------------------------------------------------------------------


def _env():
    return dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


def test_import_gear_env_does_not_import_agents_and_agents_is_light():
    code = (
        "import sys, gear_env; assert 'agents' not in sys.modules; "
        "import agents; assert 'torch' not in sys.modules and 'stable_baselines3' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=_env(), cwd=ROOT, timeout=60)


def test_rl_zoo3_trains_with_our_yaml(tmp_path):
    pytest.importorskip("rl_zoo3")
    command = [
        sys.executable, "-m", "rl_zoo3.train", "--gym-packages", "gear_env", "--env", DROP, "--algo", "ppo",
        "--conf-file", str(ROOT / "agents/hyperparams/ppo.yml"), "-n", "256", "--seed", "0", "--device", "cpu",
        "--hyperparams", "n_envs:2", "n_steps:128", "batch_size:64", "n_epochs:1",
        "--env-kwargs", "max_episode_steps:50", "--eval-freq", "-1", "-f", str(tmp_path), "--verbose", "0",
    ]  # fmt: skip
    result = subprocess.run(command, env=_env(), cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    (run,) = (tmp_path / "ppo").iterdir()
    assert (run / "gear_env-DropTest-v0.zip").exists()
    assert (run / "gear_env-DropTest-v0" / "vecnormalize.pkl").exists()
    policy = agents.load(run)  # rl-zoo3's run folder loads as well
    assert policy.algo == "ppo" and policy.env_id == DROP and policy.obs_mean is not None
    assert policy.predict(_raw_observations())[0].shape == (4, 1)


def test_ship_refuses_suites_it_would_not_read(capsys):
    from agents import ship

    ship.check_suites("Retraction", ["nominal", "in_service_monte_carlo"])
    ship.check_suites("DropTest", None)
    for env, suites, match in (
        ("Retraction", ["nope"], "unknown Retraction suite"),
        ("Retraction", [""], "unknown Retraction suite"),
        ("DropTest", ["nominal"], "DropTest's targets all count"),
    ):
        with pytest.raises(ValueError, match=match):
            ship.check_suites(env, suites)
    # On the command line a usage error before the benchmark runs (a dry run passed with no target checked).
    with pytest.raises(SystemExit) as exit_info:
        ship.main(["Retraction_td3", "--suites", "nope", "--dry-run"])
    assert exit_info.value.code == 2
    assert "unknown Retraction suite" in capsys.readouterr().err
