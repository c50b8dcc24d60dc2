"""Training sweeps on Ray Tune (agents.sweep): the plan, the table, a killed worker, an interrupted sweep resumed.

One local Ray (2 CPUs) for the module; the sweeps are 2 trials of a few hundred SAC steps with a one-drop validation.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")
pytest.importorskip("yaml")

from agents import sweep as agent_sweep  # noqa: E402
from agents import train as agent_train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DROP = "gear_env/DropTest-v0"
KNOB = str(ROOT / "agents/hyperparams/residual_knob_sac.yml")
#: A tiny SAC run: validations at 200, 400 and 600 steps on the nominal drop alone.
TINY = [
    "--env", DROP, "--algo", "sac", "--timesteps", "600", "--n-envs", "2",
    "--hyperparams", "learning_starts:100", "buffer_size:2000", "batch_size:32",
    "--env-kwargs", "max_episode_steps:100", "--eval-freq", "200", "--eval-size", "1", "--eval-suites", "nominal",
    "--checkpoint-freq", "0",
]  # fmt: skip


def _env():
    return dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


def _plan(argv, out):
    args = agent_sweep.parser().parse_args(argv)
    base = agent_train.config_from_args(
        agent_sweep.argparse.Namespace(**{**vars(args), "seed": args.seeds[0], "out": None, "tensorboard": None})
    )
    return agent_sweep.plan(base, args.seeds, agent_sweep.parse_grid(args.grid), out, args.tensorboard)


# The plan and the table (no Ray) ---------------------------------------------------------------------------


def test_seeds_and_grid_values_parse():
    assert agent_sweep.parse_seeds("0-4") == [0, 1, 2, 3, 4]
    assert agent_sweep.parse_seeds("0,2,5") == [0, 2, 5]
    assert agent_sweep.parse_seeds("0-2,7") == [0, 1, 2, 7]
    for bad in ("4-2", "1,1", "a", "-1", ""):
        with pytest.raises(agent_sweep.argparse.ArgumentTypeError):
            agent_sweep.parse_seeds(bad)
    assert agent_sweep.split_values("[450,'step'],1, 'a,b'") == ["[450,'step']", "1", "'a,b'"]
    grid = agent_sweep.parse_grid(["learning_rate=1e-4,3e-4", "train_freq=[450,'step'],1"])
    points = agent_sweep.combinations(grid)
    assert [p["name"] for p in points] == [
        "learning_rate=1e-4__train_freq=-450-step",
        "learning_rate=1e-4__train_freq=1",
        "learning_rate=3e-4__train_freq=-450-step",
        "learning_rate=3e-4__train_freq=1",
    ]
    assert points[0]["overrides"] == {"learning_rate": 1e-4, "train_freq": [450, "step"]}
    assert agent_sweep.combinations([]) == [{"name": "default", "overrides": {}, "text": {}}]
    for bad in (["gamma"], ["gamma="], ["gamma=0.9,0.9"], ["policy.net_arch=1"], ["gamma=1", "gamma=2"]):
        with pytest.raises(ValueError):
            agent_sweep.parse_grid(bad)


def test_plan_is_one_trial_per_seed_and_point_with_the_train_overrides(tmp_path):
    argv = ["--env", DROP, "--algo", "sac", "--conf-file", KNOB, "--seeds", "0,3", "--timesteps", "1000",
            "--grid", "gamma=0.99,0.999", "--grid", "env_kwargs.bottoming_penalty=1.0",
            "--grid", "residual.knob.high=0.2"]  # fmt: skip
    trials = _plan(argv, tmp_path / "sweep")
    yaml_entry = agent_train.load_hyperparams(DROP, "sac", KNOB)
    assert [(t["combination"], t["seed"]) for t in trials] == [
        ("gamma=0.99__env_kwargs.bottoming_penalty=1.0__residual.knob.high=0.2", 0),
        ("gamma=0.99__env_kwargs.bottoming_penalty=1.0__residual.knob.high=0.2", 3),
        ("gamma=0.999__env_kwargs.bottoming_penalty=1.0__residual.knob.high=0.2", 0),
        ("gamma=0.999__env_kwargs.bottoming_penalty=1.0__residual.knob.high=0.2", 3),
    ]
    for trial in trials:
        config = agent_sweep._config(trial["config"])
        assert Path(config.out) == tmp_path / "sweep" / trial["combination"] / f"seed{trial['seed']}"
        assert config.seed == trial["seed"] and config.timesteps == 1000 and not config.progress
        assert config.hyperparams == {"gamma": trial["overrides"]["gamma"]}
        # one env kwarg and one residual field changed, the rest as the YAML has them
        assert config.env_kwargs == dict(yaml_entry["env_kwargs"], bottoming_penalty=1.0)
        assert config.residual["knob"] == {"name": "margin", "low": 0.0, "high": 0.2}
        assert config.residual["base"] == "force_tracking" and config.residual["shaping"] == {"base_difference": 1.0}
        # the command recorded in train.json trains the same run with python -m agents.train
        args = agent_train.parser().parse_args(agent_sweep.shlex.split(config.command)[3:])
        again = agent_train.config_from_args(args, config.command)
        assert again.hyperparams == dict(config.hyperparams, residual=config.residual)
        assert agent_sweep.replace(again, hyperparams=config.hyperparams, residual=config.residual) == config


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--grid", "learnin_rate=1e-4,3e-4"], r"hyperparameter\(s\) \['learnin_rate'\] are not arguments of SAC"),
        (["--grid", "env_kwargs.bogus=1"], "env_kwargs .* are not arguments of gear_env/DropTest-v0"),
        (["--eval-suites", "nosuch"], "no validation suites"),
        (["--grid", "n_timesteps=1000,2000"], "--grid n_timesteps would be overridden by --timesteps"),
        (["--n-envs", "2", "--grid", "n_envs=4,8"], "--grid n_envs would be overridden by --n-envs"),
    ],
)
def test_a_plan_refuses_what_no_trial_could_run_or_would_read(tmp_path, capsys, extra, message):
    # Each was accepted, wrote the plan and failed in every trial on Ray (or trained alike under other names).
    argv = ["--env", DROP, "--algo", "sac", "--seeds", "0", "--timesteps", "1000", *extra]
    with pytest.raises(ValueError, match=message):
        _plan(argv, tmp_path / "sweep")
    with pytest.raises(SystemExit) as exit_info:
        agent_sweep.main([*argv, "--out", str(tmp_path / "cli")])
    assert exit_info.value.code == 2 and not (tmp_path / "cli").exists()
    assert "sweep" not in capsys.readouterr().out


def test_a_sweep_asking_more_cpus_than_the_cluster_has_is_refused_before_its_plan(local_ray, tmp_path):
    # Tune kept such a trial pending for ever.
    trials = _plan(["--env", DROP, "--algo", "sac", "--seeds", "0", "--timesteps", "600"], tmp_path / "sweep")
    with pytest.raises(ValueError, match="cpus_per_trial 4096 is more than the cluster's"):
        agent_sweep.sweep(trials, tmp_path / "sweep", cpus_per_trial=4096)
    assert not (tmp_path / "sweep" / agent_sweep.PLAN).exists()


def test_a_trial_wider_than_every_node_is_refused_on_a_multi_node_cluster(local_ray, tmp_path, monkeypatch):
    # Two alive 1-CPU nodes (and a dead larger one): 2 CPUs in all, but a trial runs on one node, so Tune kept a
    # 2-CPU trial pending for ever (the cluster's total was checked).
    import ray

    nodes = [{"Alive": True, "Resources": {"CPU": 1.0}}] * 2 + [{"Alive": False, "Resources": {"CPU": 8.0}}]
    monkeypatch.setattr(ray, "nodes", lambda: nodes)
    trials = _plan(["--env", DROP, "--algo", "sac", "--seeds", "0", "--timesteps", "600"], tmp_path / "sweep")
    with pytest.raises(ValueError, match=r"cpus_per_trial 2 is more than the cluster's largest node has \(1 CPUs\)"):
        agent_sweep.sweep(trials, tmp_path / "sweep", cpus_per_trial=2)
    assert not (tmp_path / "sweep" / agent_sweep.PLAN).exists()


def _entry(score, peak):
    suites = {"nominal": {"mean_peak_ground_force_W": peak, "bottoming_rate": 0.0, "mean_return": score}}
    return {"timesteps": 600, "wall_s": 1.0, "score": score, "suites": suites, "targets_met": 1}


def _stored(tmp_path, seeds):
    return {"command": "python -m agents.sweep ...", "cpus_per_trial": 1, "max_failures": 3,
            "invocations": [{"started": 0.0, "wall_time_s": 10.0, "resume": False}],
            "trials": [{"combination": "default", "overrides": {}, "grid_text": {}, "seed": s,
                        "run_dir": str(tmp_path / "default" / f"seed{s}"),
                        "config": {"env_id": DROP, "algo": "sac", "conf_file": None, "timesteps": 600,
                                   "command": "python -m agents.train ..."}} for s in seeds]}  # fmt: skip


def _results(stored, returns, peaks):
    return [
        (t, {"done": True, "final": json.dumps(_entry(r, p)), "best": json.dumps(_entry(r + 0.5, p)),
             "wall_time_s": 5.0, "trial_wall_s": 6.0, "num_timesteps": 600, "attempts": 1, "node": "n"}, None)
        for t, r, p in zip(stored["trials"], returns, peaks, strict=True)
    ]  # fmt: skip


def test_table_has_each_seed_the_mean_and_the_interquartile_mean(tmp_path):
    stored = _stored(tmp_path, (0, 1))
    results = _results(stored, [-1.0, -2.0], [2.0, 3.0])
    table = agent_sweep.collect(stored, results)
    assert table["complete"] and [r["seed"] for r in table["trials"]] == [0, 1]
    assert table["combinations"][0]["mean"]["final"]["return"] == pytest.approx(-1.5)
    assert table["combinations"][0]["mean"]["final"]["nominal peak_ground_force_W"] == pytest.approx(2.5)
    agent_sweep.write_table(table, tmp_path)
    assert json.loads((tmp_path / "sweep.json").read_text()) == table
    text = (tmp_path / "sweep.md").read_text()
    assert "| **mean** |" in text and "| 0 | 600 |" in text and "| 1 | 600 |" in text
    assert "return IQM [bootstrap CI]" in text and "| **IQM [CI]** |" in text
    with pytest.raises(RuntimeError, match="two results"):
        agent_sweep.collect(stored, results + results[:1])
    partial = agent_sweep.collect(stored, results[:1] + [(stored["trials"][1], {"done": False}, None)])
    assert not partial["complete"] and not partial["failed"] and len(partial["trials"]) == 1
    # one seed: an IQM but no interval (nothing measured about the spread between seeds)
    alone = partial["combinations"][0]["statistics"]["return"]
    assert alone == {"iqm": -1.0, "ci_low": None, "ci_high": None, "num_seeds": 1}


def test_statistics_are_the_interquartile_mean_over_the_seeds_and_its_bootstrap_interval(tmp_path):
    stored = _stored(tmp_path, (0, 1, 2, 3))
    # an outlier seed: the IQM of four (the middle two) ignores it, the mean does not
    table = agent_sweep.collect(stored, _results(stored, [-1.0, -2.0, -3.0, -10.0], [2.0, 2.2, 2.4, 5.0]))
    (combo,) = table["combinations"]
    assert combo["mean"]["final"]["return"] == pytest.approx(-4.0)
    stats = combo["statistics"]
    assert set(stats) == {"return", "nominal peak_ground_force_W", "nominal bottoming_rate"}  # not "targets met"
    ret, peak = stats["return"], stats["nominal peak_ground_force_W"]
    assert ret["iqm"] == pytest.approx(-2.5) and peak["iqm"] == pytest.approx(2.3) and ret["num_seeds"] == 4
    for figure in (ret, peak):
        assert figure["ci_low"] < figure["iqm"] < figure["ci_high"]
    # the interval's bounds are IQMs of resamples of the four values: within their range, and the same as
    # baselines.stats gives on the (seeds, 1) array
    from baselines.stats import iqm_interval

    assert -10.0 <= ret["ci_low"] and ret["ci_high"] <= -1.0
    expected = iqm_interval([[-1.0], [-2.0], [-3.0], [-10.0]], confidence=agent_sweep.CONFIDENCE)
    assert (ret["iqm"], ret["ci_low"], ret["ci_high"]) == pytest.approx(expected, rel=1e-12)
    assert stats["nominal bottoming_rate"] == {"iqm": 0.0, "ci_low": 0.0, "ci_high": 0.0, "num_seeds": 4}
    agent_sweep.write_table(table, tmp_path)
    text = (tmp_path / "sweep.md").read_text()
    cell = f"-2.5 [{ret['ci_low']:.4g}, {ret['ci_high']:.4g}]"
    summary = next(line for line in text.splitlines() if line.startswith("| default | 4 |"))
    assert summary.endswith(f"| {cell} |")
    assert agent_sweep.STATISTICS_NOTE in text


def test_importing_agents_and_the_sweep_does_not_import_ray():
    code = "import sys, agents, agents.sweep, agents.train; assert 'ray' not in sys.modules, 'ray imported'"
    subprocess.run([sys.executable, "-c", code], check=True, env=_env(), cwd=ROOT, timeout=120)


# Sweeps on a local Ray -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray of 2 CPUs for the module (or the one another module left running): ``(address, CPUs)``, the
    address of its GCS being what ``--address`` takes."""
    ray = pytest.importorskip("ray")
    pytest.importorskip("ray.tune")
    started = not ray.is_initialized()
    if started:
        ray.init(address="local", num_cpus=2, include_dashboard=False)
    yield ray.get_runtime_context().gcs_address, int(ray.cluster_resources()["CPU"])
    if started:
        ray.shutdown()


def _files(run_dir: Path) -> dict:
    return {str(p.relative_to(run_dir)): p.stat().st_mtime_ns for p in sorted(run_dir.rglob("*")) if p.is_file()}


def test_a_killed_worker_is_retried_and_every_trial_reported_once(local_ray, tmp_path):
    out = tmp_path / "sweep"
    trials = _plan([*TINY, "--seeds", "0,1"], out)
    victim = out / "default" / "seed0"
    killed = {}

    def kill_after_the_first_validation():
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline:
            marker = victim / agent_sweep.TRIAL_FILE
            if (victim / "best" / "train.json").exists() and marker.exists():
                info = json.loads(marker.read_text())
                killed.update(info, unfinished=not (victim / "train.json").exists())
                os.kill(info["pid"], signal.SIGKILL)
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_after_the_first_validation, daemon=True)
    killer.start()
    table = agent_sweep.sweep(trials, out, cpus_per_trial=1, max_failures=2)
    killer.join(timeout=5)
    assert killed.get("attempts") == 1 and killed["unfinished"], f"the worker was not killed mid-run: {killed}"
    assert table["complete"] and not table["failed"]
    assert sorted((r["combination"], r["seed"]) for r in table["trials"]) == [("default", 0), ("default", 1)]
    by_seed = {r["seed"]: r for r in table["trials"]}
    assert by_seed[0]["attempts"] == 2 and by_seed[1]["attempts"] == 1
    retried = json.loads((victim / agent_sweep.TRIAL_FILE).read_text())
    assert retried["pid"] != killed["pid"] and retried["numba_threads"] == killed["numba_threads"] == 1
    for seed, record in by_seed.items():
        run = json.loads((Path(record["run_dir"]) / "train.json").read_text())
        assert run["seed"] == seed and run["num_timesteps"] == record["num_timesteps"] == 600
        assert record["final"] == json.loads(json.dumps(run["validation"]["final"]))
        assert [h["timesteps"] for h in run["validation"]["history"]] == [200, 400, 600]
        assert (Path(record["run_dir"]) / "model.zip").exists() and (Path(record["run_dir"]) / "best").is_dir()
        assert record["command"].startswith("python -m agents.train ") and f"--seed {seed}" in record["command"]
    assert json.loads((out / "sweep.json").read_text())["trials"] == table["trials"]
    assert "default" in (out / "sweep.md").read_text()


def test_an_interrupted_sweep_resumes_without_rerunning_the_finished_trial(local_ray, tmp_path):
    import numba

    out = tmp_path / "sweep"
    address, cpus = local_ray
    # all the CPUs of the module's Ray per trial: one trial at a time, through --address as on a cluster
    command = [sys.executable, "-m", "agents.sweep", *TINY, "--seeds", "0,1", "--out", str(out),
               "--cpus-per-trial", str(cpus), "--address", address]  # fmt: skip
    proc = subprocess.Popen(command, cwd=ROOT, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line)
            if line.startswith("finished "):
                break
        finished_line = lines[-1] if lines else ""
        assert finished_line.startswith("finished "), "".join(lines[-40:])
        name = finished_line.split()[1]  # default_seed<k>
        first = out / "default" / name.removeprefix("default_")
        before = _files(first)
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    log = "".join(lines) + rest
    assert proc.returncode == 130, log[-4000:]
    interrupted = json.loads((out / "sweep.json").read_text())
    assert not interrupted["complete"] and len(interrupted["trials"]) == 1, log[-4000:]
    assert "train.json" in before and "model.zip" in before

    assert agent_sweep.main(["--resume", "--out", str(out)]) == 0
    table = json.loads((out / "sweep.json").read_text())
    assert table["complete"] and [r["seed"] for r in table["trials"]] == [0, 1]
    assert [i["resume"] for i in table["invocations"]] == [False, True]
    assert _files(first) == before  # the finished trial was not run again: its files are untouched
    threads = json.loads((first / agent_sweep.TRIAL_FILE).read_text())["numba_threads"]
    assert threads == min(cpus, numba.config.NUMBA_NUM_THREADS)  # its CPUs
    done = {r["seed"]: r for r in table["trials"]}
    assert done[int(name.removeprefix("default_seed"))]["attempts"] == 1
    other = 1 - int(name.removeprefix("default_seed"))
    assert (Path(done[other]["run_dir"]) / "model.zip").exists()
