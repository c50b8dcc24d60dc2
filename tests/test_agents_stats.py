"""Learned controllers over seeds: ``agents.train --seeds``, ``agents.evaluate`` over seeds (the interquartile mean
of the normalized score with its stratified bootstrap interval, the shipping rule), and shipped seeds as the
benchmark's ``seed_factories``.

Two PPO runs of 256 steps (seeds 0 and 1) trained once for the module; the evaluation runs the nominal drop and
a 4-drop Monte-Carlo batch.
"""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")
pytest.importorskip("yaml")

import agents  # noqa: E402
from agents import evaluate as agent_evaluate  # noqa: E402
from agents import train as agent_train  # noqa: E402
from agents.policy import policy_seeds  # noqa: E402

DROP = "gear_env/DropTest-v0"
TINY = dict(
    timesteps=256, n_envs=4, hyperparams={"n_steps": 64, "batch_size": 64, "n_epochs": 1},
    env_kwargs={"max_episode_steps": 100}, eval_freq=0, eval_size=4, eval_suites=("nominal", "monte_carlo"),
    checkpoint_freq=0, progress=False, verbose=0,
)  # fmt: skip
#: Monte-Carlo drops in the evaluation (the suite's first ones, as the benchmark's seeds give them).
MC_DROPS = 4

pytestmark = pytest.mark.usefixtures("one_torch_thread", "restore_agent_registry")


@pytest.fixture(scope="module")
def two_seeds(tmp_path_factory):
    """``agents.train.train_seeds`` of a tiny PPO over seeds 0 and 1: ``(directory, records)``."""
    out = tmp_path_factory.mktemp("seeds")
    records = agent_train.train_seeds(agent_train.TrainConfig(DROP, "ppo", **TINY), [0, 1], out)
    return out, records


@pytest.fixture
def small_monte_carlo(monkeypatch):
    """The benchmark's DropTest suites cut to the nominal drop and the Monte-Carlo one, at :data:`MC_DROPS` drops
    under ``quick``."""
    from dataclasses import replace

    from baselines import benchmark

    bench = benchmark.ENVS["DropTest"]
    suites = {s.name: s for s in bench.suites}
    monkeypatch.setattr(bench, "suites", [suites["nominal"], replace(suites["monte_carlo"], quick_num_envs=MC_DROPS)])


# --seeds -----------------------------------------------------------------------------------------------------


def test_seeds_option_is_the_sweeps_syntax_and_excludes_seed():
    parser = agent_train.parser()
    assert parser.parse_args(["--seeds", "0-2,7"]).seeds == [0, 1, 2, 7]
    assert parser.parse_args([]).seeds is None and parser.parse_args(["--seed", "3"]).seed == 3
    for argv in (["--seeds", "0-2", "--seed", "1"], ["--seeds", "1,1"], ["--seeds", "3-1"]):
        with pytest.raises(SystemExit):
            parser.parse_args(argv)


def test_seeds_train_the_configuration_once_per_seed_into_seed_directories(tmp_path, monkeypatch):
    calls = []

    def fake_train(config, on_validation=None):
        calls.append(config)
        config.out_dir.mkdir(parents=True)
        record = {"seed": config.seed, "wall_time_s": 1.0, "validation": {"final": {"score": -1.0, "suites": {}}}}
        (config.out_dir / "train.json").write_text(json.dumps(record))
        return record

    monkeypatch.setattr(agent_train, "train", fake_train)
    out = tmp_path / "runs"
    argv = ["--env", "DropTest", "--algo", "sac", "--seeds", "0,2", "--timesteps", "500", "--out", str(out),
            "--tensorboard", "--no-progress"]  # fmt: skip
    assert agent_train.main(argv) == 0
    assert [c.seed for c in calls] == [0, 2]
    for config in calls:
        assert config.out_dir == out / f"seed{config.seed}" and config.timesteps == 500 and config.algo == "sac"
        assert Path(config.tensorboard) == out / "tb" / f"seed{config.seed}"
        # each run records the single-seed command that trains it alone
        assert f"--seed {config.seed} " in config.command and config.command.endswith(f"--out {config.out_dir}")
    assert json.loads((out / agent_train.SEEDS_FILE).read_text())["runs"] == {"0": "seed0", "2": "seed2"}
    assert agent_evaluate.seed_runs(out) == {0: out / "seed0", 2: out / "seed2"}


@pytest.mark.parametrize(
    "argv, named",
    [
        (["--timesteps", "-5"], "TrainConfig.timesteps"),
        (["--env", "NoSuchGear"], "TrainConfig.env_id"),
        (["--seeds", "0,1", "--eval-size", "0"], "TrainConfig.eval_size"),
        (["--seeds", "0,1", "--env", "NoSuchGear"], "NoSuchGear"),
    ],
)
def test_a_value_the_configuration_refuses_is_a_usage_error(argv, named, monkeypatch, capsys):
    monkeypatch.setattr(agent_train, "train", lambda *a, **k: pytest.fail("trained with a refused value"))
    with pytest.raises(SystemExit) as exit_info:
        agent_train.main(["--algo", "sac", "--no-progress", *argv])
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err


def test_seed_runs_read_a_sweeps_layout(tmp_path):
    for combination in ("gamma=0.9", "gamma=0.99"):
        for seed in (0, 1):
            run = tmp_path / combination / f"seed{seed}"
            run.mkdir(parents=True)
            (run / "train.json").write_text(json.dumps({"seed": seed}))
    with pytest.raises(ValueError, match="several combinations"):
        agent_evaluate.seed_runs(tmp_path)
    runs = agent_evaluate.seed_runs(tmp_path, "gamma=0.99")
    assert runs == {0: tmp_path / "gamma=0.99/seed0", 1: tmp_path / "gamma=0.99/seed1"}
    assert agent_evaluate.seed_runs(tmp_path / "gamma=0.9") == {
        0: tmp_path / "gamma=0.9/seed0",
        1: tmp_path / "gamma=0.9/seed1",
    }
    with pytest.raises(FileNotFoundError):
        agent_evaluate.seed_runs(tmp_path / "gamma=0.9" / "seed0")


def test_seed_runs_are_real_trainings(two_seeds):
    out, records = two_seeds
    assert [r["seed"] for r in records] == [0, 1] and all(r["num_timesteps"] == 256 for r in records)
    for seed in (0, 1):
        saved = json.loads((out / f"seed{seed}" / "train.json").read_text())
        assert saved["seed"] == seed and (out / f"seed{seed}" / "model.zip").exists()
        assert [v["name"] for v in saved["validation_set"]] == ["nominal", "monte_carlo"]
    weights = [agents.load(out / f"seed{s}").model.policy.state_dict() for s in (0, 1)]
    assert any(not np.array_equal(weights[0][k], weights[1][k]) for k in weights[0])  # two seeds, two policies


# The shipping rule --------------------------------------------------------------------------------------------


def _record(returns: dict, score=0.0):
    suites = {name: {"mean_return": value} for name, value in returns.items()}
    return {"validation": {"final": {"score": score, "suites": suites}}}


def test_shipping_rule_is_the_median_seed_of_the_last_validation_suite():
    # last suite "monte_carlo": 3, 1, 5, 2, 4 over seeds 0-4 -> the median 3 is seed 0's; "nominal" ranks otherwise
    records = {s: _record({"nominal": -s, "monte_carlo": v}, score=10 - s) for s, v in enumerate([3, 1, 5, 2, 4])}
    ship = agent_evaluate.shipping_seed(records)
    assert ship["seed"] == 0 and ship["rule"] == "median_final_return"
    assert ship["values"] == {0: 3.0, 1: 1.0, 2: 5.0, 3: 2.0, 4: 4.0} and "monte_carlo" in ship["description"]
    assert agent_evaluate.shipping_seed(records, "median_final_return:nominal")["seed"] == 2  # -0..-4: median -2
    assert agent_evaluate.shipping_seed(records, "median_final_score")["seed"] == 2  # 10..6: median 8
    assert agent_evaluate.shipping_seed(records, "seed:4")["seed"] == 4
    # an even count: the lower of the two middle values (1, 2, 3, 4 -> 2); ties to the lower seed
    even = {s: _record({"monte_carlo": v}) for s, v in zip((5, 6, 7, 8), (4, 2, 1, 3), strict=True)}
    assert agent_evaluate.shipping_seed(even)["seed"] == 6
    assert agent_evaluate.shipping_seed({3: _record({"m": 1.0}), 1: _record({"m": 1.0})})["seed"] == 1
    # Seeds 1 and 2 both at the median value 1.0: the lower one (ranking by (value, seed) gave seed 2).
    tied = {s: _record({"m": v}) for s, v in zip((0, 1, 2), (2.0, 1.0, 1.0), strict=True)}
    assert agent_evaluate.shipping_seed(tied)["seed"] == 1
    for bad in ("best", "seed:9", "seed:x", "median_final_return:far25_limit", "median_final_score:nominal"):
        with pytest.raises(ValueError):
            agent_evaluate.shipping_seed(records, bad)


# Evaluation over seeds -----------------------------------------------------------------------------------------


def test_evaluation_over_seeds_gives_each_suites_interquartile_mean_and_interval(
    two_seeds, small_monte_carlo, tmp_path
):
    from baselines import benchmark, optimum
    from baselines.stats import iqm, iqm_interval

    out, records = two_seeds
    scored = []
    report = agent_evaluate.evaluate_seeds(agent_evaluate.seed_runs(out), quick=True, out=tmp_path, progress=False)
    assert report["seeds"] == [0, 1] and report["env"] == "DropTest" and report["model"] == "best"
    assert [e["suite"] for e in report["suites"]] == ["nominal", "monte_carlo"]  # the suites validated on
    expected_ship = agent_evaluate.shipping_seed({r["seed"]: r for r in records})["seed"]
    assert report["shipping"]["seed"] == expected_ship
    # passive's per-drop peaks are the benchmark's own passive row on the same drops
    rows = benchmark.run(["DropTest"], ["passive"], quick=True, out=tmp_path / "bench", plots=False, progress=False)
    passive = {r["suite"]: r for r in rows["rows"]}
    for entry in report["suites"]:
        drops = 1 if entry["suite"] == "nominal" else MC_DROPS
        assert entry["num_seeds"] == 2 and entry["num_drops"] == drops
        peaks = np.array([entry["peak_ground_force_W"][s] for s in ("0", "1")])
        assert peaks.shape == (2, drops) and np.all(peaks > 1.0)
        figure = (entry["iqm_peak_ground_force_W"], entry["iqm_peak_ground_force_W_ci_low"],
                  entry["iqm_peak_ground_force_W_ci_high"])  # fmt: skip
        assert figure == pytest.approx(iqm_interval(peaks), rel=1e-12) and figure[1] <= figure[0] <= figure[2]
        np.testing.assert_allclose(entry["seed_mean_peak_ground_force_W"], peaks.mean(axis=1), rtol=1e-12)
        if optimum.optima(entry["suite"]) is None:  # no recorded optima: no score, and nothing made up for one
            assert not {"normalized_scores", "iqm_normalized_score", "zero_peaks_W"} & set(entry)
            continue
        scored.append(entry["suite"])
        assert np.mean(entry["zero_peaks_W"]) == pytest.approx(passive[entry["suite"]]["mean_peak_ground_force_W"])
        scores = np.array([entry["normalized_scores"][s] for s in ("0", "1")])
        n = min(len(optimum.optima(entry["suite"])), drops)  # the drops run that have optima
        assert scores.shape == (2, n) and entry["num_scored_drops"] == n
        for i, seed in enumerate(("0", "1")):
            again = optimum.normalized_scores(entry["suite"], np.array(entry["peak_ground_force_W"][seed]),
                                              np.array(entry["zero_peaks_W"]))  # fmt: skip
            np.testing.assert_array_equal(scores[i], again)
        assert entry["iqm_ci_low"] <= entry["iqm_normalized_score"] <= entry["iqm_ci_high"]
        assert entry["iqm_normalized_score"] == pytest.approx(iqm(scores), rel=1e-12)
        assert (entry["iqm_normalized_score"], entry["iqm_ci_low"], entry["iqm_ci_high"]) == pytest.approx(
            iqm_interval(scores), rel=1e-12
        )
        assert entry["mean_normalized_score"] == pytest.approx(scores.mean(), rel=1e-12)
        np.testing.assert_allclose(entry["seed_mean_normalized_scores"], scores.mean(axis=1), rtol=1e-12)
    assert "nominal" in scored  # the paper's drop has its optimum recorded
    # the nominal drop's per-seed peak is the benchmark's figure of that seed's policy
    agents.register_agents([("seed1", out / "seed1" / "best")])
    run = benchmark.run(["DropTest"], ["agent:seed1"], quick=True, out=tmp_path / "b1", plots=False, progress=False)
    row = run["rows"][0]
    assert report["suites"][0]["peak_ground_force_W"]["1"] == [pytest.approx(row["mean_peak_ground_force_W"])]
    saved = json.loads((tmp_path / "evaluation.json").read_text())
    assert saved["suites"] == json.loads(json.dumps(report["suites"]))
    text = (tmp_path / "evaluation.md").read_text()
    assert f"Shipped seed: **{expected_ship}**" in text and "| nominal | 2 |" in text
    assert (tmp_path / "evaluation.png").stat().st_size > 10_000


def test_evaluate_command_over_seeds(two_seeds, tmp_path, capsys):
    out, _ = two_seeds
    argv = ["--runs", str(out / "seed0"), str(out / "seed1" / "best"), "--suites", "nominal", "--rule", "seed:1",
            "--model", "final", "--out", str(tmp_path), "--no-plots", "--no-progress"]  # fmt: skip
    assert agent_evaluate.main(argv) == 0
    report = json.loads((tmp_path / "evaluation.json").read_text())
    assert report["shipping"]["seed"] == 1 and report["model"] == "final" and report["seeds"] == [0, 1]
    assert [e["suite"] for e in report["suites"]] == ["nominal"] and not (tmp_path / "evaluation.png").exists()
    assert "Shipped seed: **1**" in capsys.readouterr().out
    with pytest.raises(ValueError, match="at least 2 runs"):
        agent_evaluate.evaluate_seeds([out / "seed0"], progress=False)
    with pytest.raises(ValueError, match="far25_typo"):
        agent_evaluate.evaluate_seeds([out / "seed0", out / "seed1"], suites=["far25_typo"], progress=False)


# Shipped seeds -----------------------------------------------------------------------------------------------


def _ship_with_seeds(two_seeds, dest: Path, listing: bool) -> Path:
    """A policy directory with its seeds: ``agents.ship.ship_seeds``' ``seeds/seed<k>/`` (exported policies), or
    the run directories themselves listed in ``seeds.json``."""
    from agents.ship import ship_seeds

    out, _ = two_seeds
    shutil.copytree(out / "seed0" / "best", dest)  # the agent itself (its shipped seed)
    if not listing:
        shipped = ship_seeds(agent_evaluate.seed_runs(out), dest)
        assert shipped == {s: dest / "seeds" / f"seed{s}" for s in (0, 1)}
        assert (
            not (dest / "seeds" / "seed0" / "model.zip").exists() and (dest / "seeds" / "seed0" / "policy.pt").exists()
        )
        return dest
    for seed in (0, 1):
        shutil.copytree(
            out / f"seed{seed}", dest / "runs" / f"seed{seed}", ignore=shutil.ignore_patterns("checkpoints")
        )
    (dest / "seeds.json").write_text(json.dumps({"runs": {"0": "runs/seed0", "1": "runs/seed1"}}))
    return dest


def test_shipping_refuses_a_seed_the_rule_did_not_pick(two_seeds):
    from agents.ship import NotTheRulesSeed, check_shipping_rule

    out, records = two_seeds
    runs = agent_evaluate.seed_runs(out)
    chosen = agent_evaluate.shipping_seed({r["seed"]: r for r in records})["seed"]
    assert check_shipping_rule(out / f"seed{chosen}" / "best", runs)["seed"] == chosen
    with pytest.raises(NotTheRulesSeed, match=f"picks seed {chosen}") as refused:
        check_shipping_rule(out / f"seed{1 - chosen}" / "best", runs)
    # What --force records as the rule's choice (it once recorded none).
    assert refused.value.shipping["seed"] == chosen
    # A rule that picks nothing is not a refusal --force could override.
    with pytest.raises(ValueError, match="unknown rule") as unknown:
        check_shipping_rule(out / f"seed{chosen}", runs, "best")
    assert not isinstance(unknown.value, NotTheRulesSeed)
    assert check_shipping_rule(out / f"seed{1 - chosen}", runs, f"seed:{1 - chosen}")["seed"] == 1 - chosen
    with pytest.raises(ValueError, match="not one of the runs"):
        check_shipping_rule(out / f"seed{chosen}", {1 - chosen: runs[1 - chosen]})


@pytest.mark.parametrize("listing", [False, True], ids=["seeds_dirs", "seeds_json"])
def test_an_agent_with_its_seeds_registers_one_factory_per_seed(two_seeds, tmp_path, listing):
    from baselines.benchmark import ENVS
    from baselines.controller import AGENT_LOADERS

    out, _ = two_seeds
    folder = _ship_with_seeds(two_seeds, tmp_path / "DropTest_ppo", listing)
    expected = {
        s: (folder / "runs" / f"seed{s}" / "best" if listing else folder / "seeds" / f"seed{s}") for s in (0, 1)
    }
    assert policy_seeds(folder) == expected
    (name,) = agents.register_agents([("seeded", folder)])
    loader = AGENT_LOADERS["seeded"]
    assert name == "agent:seeded" and [f.seed for f in loader.seed_factories] == [0, 1]
    suite = ENVS["DropTest"].suites[0]
    calibration = ENVS["DropTest"].calibration(suite)
    width = agents.load(folder).observation_space.shape[0]
    obs = np.random.default_rng(0).uniform(-1, 1, (16, width))
    for factory in loader.seed_factories:
        controller = factory("DropTest", suite.config, **calibration)
        # both layouts ship each seed's best/ model
        reference = agents.load(out / f"seed{factory.seed}" / "best").controller(suite.config, **calibration)
        assert controller.name == f"agent:seeded/seed{factory.seed}"
        np.testing.assert_array_equal(controller(obs), reference(obs))
    actions = [f("DropTest", suite.config, **calibration)(obs) for f in loader.seed_factories]
    assert not np.array_equal(actions[0], actions[1])
    with pytest.raises(KeyError, match="Retraction"):
        loader.seed_factories[0]("Retraction", suite.config)


def test_the_benchmark_runs_a_shipped_agents_seeds_as_the_evaluation_does(two_seeds, small_monte_carlo, tmp_path):
    from baselines import benchmark

    folder = _ship_with_seeds(two_seeds, tmp_path / "DropTest_ppo", listing=False)
    agents.register_agents([("seeded", folder)])
    run = benchmark.run(["DropTest"], ["passive", "agent:seeded"], quick=True, out=tmp_path / "bench", plots=False,
                        progress=False)  # fmt: skip
    row = next(r for r in run["rows"] if r["suite"] == "nominal" and r["controller"] == "agent:seeded")
    seeds = [folder / "seeds" / f"seed{s}" for s in (0, 1)]
    report = agent_evaluate.evaluate_seeds(seeds, suites=["nominal"], quick=True, model="final", progress=False)
    (entry,) = report["suites"]
    # the shipped seeds keep their runs' validation: the shipping rule picks as on the runs
    assert report["shipping"] == agent_evaluate.shipping_seed({r["seed"]: r for r in two_seeds[1]})
    assert row["num_seeds"] == entry["num_seeds"] == 2
    for key in ("iqm_normalized_score", "iqm_ci_low", "iqm_ci_high", "mean_normalized_score"):
        assert row[key] == pytest.approx(entry[key], rel=1e-12), key
    assert row["seed_mean_normalized_scores"] == pytest.approx(entry["seed_mean_normalized_scores"], rel=1e-12)


def test_the_shipped_single_seed_policies_have_no_seed_factories():
    from baselines.controller import AGENT_LOADERS

    names = agents.register_agents()
    assert names, "no shipped policies"
    for name in names:
        loader = AGENT_LOADERS[name.removeprefix("agent:")]
        assert not hasattr(loader, "seed_factories")
    for folder in agents.shipped_policies():
        assert policy_seeds(folder) == {}
