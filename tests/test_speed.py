"""The speed benchmark runs and writes its numbers; it asserts no timings (those vary by machine)."""

import importlib.metadata
import json
import sys

import pytest

from gear_env import speed
from gear_env.registry import VERSIONS


def test_speed_benchmark_writes_its_figures(tmp_path, capsys):
    out = tmp_path / "speed.json"
    results = speed.run(["--batch", "8", "--no-envs", "--out", str(out)])
    written = json.loads(out.read_text())
    assert written == json.loads(json.dumps(results))
    drop = written["drop_test"]
    assert drop["batch_size"] == 8
    for key in ("single_drop_test_s", "solve_ivp_rk45_rtol1e-6_s", "core_batch_per_drop_s"):
        assert drop[key] > 0.0
    assert "single_drop_test_s" in capsys.readouterr().out


def test_speed_benchmark_runs_without_scipy(tmp_path, monkeypatch):
    # gear-env-speed is a core script and scipy an extra: only the solve_ivp comparison needs it.
    monkeypatch.setitem(sys.modules, "scipy.integrate", None)
    drop = speed.run(["--batch", "8", "--no-envs", "--out", str(tmp_path / "speed.json")])["drop_test"]
    assert "solve_ivp_rk45_rtol1e-6_s" not in drop and drop["core_batch_per_drop_s"] > 0.0


def test_markdown_table_of_a_tiny_run(tmp_path):
    argv = ["--batch", "4", "--steps", "5", "--vector-sizes", "1,2", "--vector-steps", "2", "--repeats", "1"]
    argv += ["--autoreset-size", "2"]
    results = speed.run([*argv, "--out", str(tmp_path / "out")])
    written = json.loads((tmp_path / "out" / "speed.json").read_text())
    assert written == json.loads(json.dumps(results))
    lines = (tmp_path / "out" / "speed.md").read_text().splitlines()
    assert lines[0].startswith("Measured by `python -m gear_env.speed --batch 4 ")
    assert f"{results['machine']['cpus']} cores" in lines[0]
    assert lines[2] == "| Section | Figure | Value | × Pendulum-v1 |"
    end = lines.index("", 4)
    table = lines[4:end]
    rows = {row.split(" | ")[1].strip("`"): row.strip("|").split(" | ") for row in table}
    measured = [name for section in ("drop_test", "environments") for name in results[section]]
    assert list(rows) == measured
    for name, (_, _, _, ratio) in rows.items():
        # A ratio to Pendulum-v1 on every steps-per-second figure, and on no other.
        assert bool(ratio.strip()) == ("steps_per_s" in name), name
    assert rows["pendulum_steps_per_s"][3].strip() == "1"
    # Every rate has its ratio, timed beside Pendulum-v1; Pendulum's own samples are counted.
    assert {name for name in rows if "steps_per_s" in name} == set(results["ratios"])
    assert results["environments"]["pendulum_samples"] > len(VERSIONS)
    assert {"retraction_vector_env_steps_per_s_n2", "actuator_single_env_steps_per_s"} <= set(rows)
    # Whole episodes with autoreset for every registered id, and the targets measured at these sizes.
    assert {"autoreset_env_steps_per_s_n2", "retraction_v1_autoreset_env_steps_per_s_n2"} <= set(rows)
    assert all(value > 0.0 for value in results["environments"].values())
    checked = [(check["figure"], check["reference"]) for check in results["targets"]]
    assert ("retraction_vector_env_steps_per_s_n1", "retraction_single_env_steps_per_s") in checked
    assert all(not figure.endswith("_n4096") for figure, _ in checked)  # not measured in this run
    assert lines[end + 1] == "| Target | Ratio | Minimum | Met |"


def test_a_ratio_pairs_each_repeat_with_the_pendulum_timings_just_before_and_after_it(monkeypatch):
    reference = speed.PendulumReference()
    calls = []
    # Pendulum-v1's rates (steps/s) before and after each repeat: 300 after the first, 100 at every other sample.
    rates = iter([100.0, 300.0, 100.0, 100.0, 100.0, 100.0])

    def pendulum_rate(duration):
        calls.append(("pendulum", duration))
        return next(rates)

    monkeypatch.setattr(reference, "_pendulum_rate", pendulum_rate)
    # Each repeat takes 0.5 s of the fake clock for 100 steps (200 steps/s).
    clock = iter([0.0, 0.5, 1.0, 1.5, 2.0, 2.5])
    monkeypatch.setattr(speed.time, "perf_counter", lambda: next(clock))
    run, prepare = lambda: calls.append("run"), lambda: calls.append("prepare")
    assert reference.measure("figure", run, 100, 3, prepare) == 200.0
    # Sampled after the untimed preparation, right before the timing: the first for FIRST_BEFORE, then for
    # as long as the repeat before.
    first = ["prepare", ("pendulum", reference.FIRST_BEFORE), "run", ("pendulum", 0.5)]
    assert calls == first + ["prepare", ("pendulum", 0.5), "run", ("pendulum", 0.5)] * 2
    # Repeat ratios 200/200, 200/100 and 200/100: the median is 2.  Reusing the sample after the first repeat
    # (300) as the second's before would give the second 200/200 and a median of 1; the best rate over the
    # fastest sample says 0.67.
    assert reference.ratios == {"figure": 2.0}
    assert reference.samples == [100.0, 300.0, 100.0, 100.0, 100.0, 100.0]
    figures = reference.figures()
    assert figures["pendulum_steps_per_s"] == 300.0 and figures["pendulum_slowest_steps_per_s"] == 100.0
    assert figures["pendulum_samples"] == 6
    ratios = reference.all_ratios()
    assert list(ratios)[:2] == ["pendulum_steps_per_s", "pendulum_slowest_steps_per_s"]
    assert ratios["pendulum_steps_per_s"] == 1.0 and ratios["figure"] == 2.0
    reference.close()


def test_targets_are_ratios_of_the_same_run():
    environments = {
        "pendulum_steps_per_s": 1000.0,
        "retraction_vector_env_steps_per_s_n4096": 10_500.0,
        "retraction_v1_vector_env_steps_per_s_n4096": 9_000.0,
        "actuator_vector_env_steps_per_s_n1": 500.0,
        "actuator_single_env_steps_per_s": 400.0,
        "single_env_steps_per_s": 1999.0,
        "vector_env_steps_per_s_n4096": 40_000.0,
        "droptest_v1_vector_env_steps_per_s_n4096": 19_000.0,
    }
    checks = {(c["figure"], c["reference"]): c for c in speed.check_targets(environments)}
    assert set(checks) == {
        ("retraction_vector_env_steps_per_s_n4096", "pendulum_steps_per_s"),
        ("retraction_v1_vector_env_steps_per_s_n4096", "pendulum_steps_per_s"),
        ("actuator_vector_env_steps_per_s_n1", "actuator_single_env_steps_per_s"),
        ("single_env_steps_per_s", "pendulum_steps_per_s"),
        ("vector_env_steps_per_s_n4096", "pendulum_steps_per_s"),
        ("droptest_v1_vector_env_steps_per_s_n4096", "pendulum_steps_per_s"),
        ("droptest_v1_vector_env_steps_per_s_n4096", "vector_env_steps_per_s_n4096"),
    }
    v0 = checks[("retraction_vector_env_steps_per_s_n4096", "pendulum_steps_per_s")]
    assert (v0["ratio"], v0["minimum"], v0["passed"]) == (10.5, 10.0, True)
    assert not checks[("retraction_v1_vector_env_steps_per_s_n4096", "pendulum_steps_per_s")]["passed"]
    assert checks[("actuator_vector_env_steps_per_s_n1", "actuator_single_env_steps_per_s")]["ratio"] == 1.25
    assert not checks[("single_env_steps_per_s", "pendulum_steps_per_s")]["passed"]  # 1.999 < 2
    versions = checks[("droptest_v1_vector_env_steps_per_s_n4096", "vector_env_steps_per_s_n4096")]
    assert (versions["ratio"], versions["minimum"], versions["passed"]) == (0.475, 0.5, False)


def test_markdown_table_without_the_environments_has_no_ratio():
    results = {"machine": {"cpus": 2, "python": "3.11"}, "drop_test": {"batch_env_steps_per_s": 1.0e6, "batch_size": 8}}
    text = speed.markdown_table(results, "python -m gear_env.speed --no-envs", date="2025-01-01", cpu="Some CPU")
    assert (
        text.splitlines()[0]
        == "Measured by `python -m gear_env.speed --no-envs` on 2025-01-01: Some CPU, 2 cores, Python 3.11."
    )
    assert "| drop_test | `batch_env_steps_per_s` | 1,000,000 |  |" in text
    assert "| drop_test | `batch_size` | 8 |  |" in text


@pytest.mark.parametrize("argv", [["--batch", "-1"], ["--steps", "0"], ["--vector-sizes", "1,0"], ["--repeats", "x"]])
def test_bad_counts_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as stop:
        speed.main(argv)
    assert stop.value.code == 2 and "argument" in capsys.readouterr().err


class _FakeReference:
    def figures(self):
        return {"pendulum_steps_per_s": 1.0}

    def all_ratios(self):
        return {"pendulum_steps_per_s": 1.0}

    def close(self):
        pass


@pytest.fixture
def fake_timings(monkeypatch):
    """The command's timings replaced by fakes that record their arguments (nothing is timed)."""
    calls = {}

    def drop_speed(batch_size, reference):
        calls["drop_speed"] = batch_size
        return {"batch_size": batch_size}

    def env_speed(*args):
        calls["env_speed"] = args[:-1]
        return {"single_env_steps_per_s": 1.0}

    def autoreset_speed(size, reference):
        calls["autoreset_speed"] = size
        return {}

    monkeypatch.setattr(speed, "PendulumReference", _FakeReference)
    monkeypatch.setattr(speed, "drop_speed", drop_speed)
    monkeypatch.setattr(speed, "env_speed", env_speed)
    monkeypatch.setattr(speed, "autoreset_speed", autoreset_speed)
    return calls


def test_the_console_script_exits_0_after_a_run(tmp_path, fake_timings, capsys):
    (script,) = importlib.metadata.entry_points(group="console_scripts", name="gear-env-speed")
    with pytest.raises(SystemExit) as stop:
        sys.exit(script.load()(["--out", str(tmp_path / "speed.json")]))  # what the generated wrapper does
    assert stop.value.code in (0, None)
    captured = capsys.readouterr()
    assert captured.err == "" and "wrote" in captured.out
    assert json.loads((tmp_path / "speed.json").read_text())["drop_test"] == {"batch_size": 4096}


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        ([], ((1000, (1, 64, 1024, 4096), 100, 9), 4096)),
        (["--steps", "5", "--vector-sizes", "2", "--repeats", "1", "--autoreset-size", "0"], ((5, (2,), 100, 1), None)),
    ],
)
def test_the_environment_options_reach_the_timings(argv, expected, tmp_path, fake_timings):
    speed.main([*argv, "--out", str(tmp_path / "speed.json")])
    assert (fake_timings["env_speed"], fake_timings.get("autoreset_speed")) == expected


@pytest.mark.parametrize(
    "option",
    [
        ["--steps", "5"],
        ["--vector-sizes", "1,2"],
        ["--vector-steps", "2"],
        ["--repeats", "1"],
        ["--autoreset-size", "0"],
    ],
)
def test_environment_options_with_no_envs_are_usage_errors(option, tmp_path, fake_timings, capsys):
    with pytest.raises(SystemExit) as stop:
        speed.main(["--no-envs", *option, "--out", str(tmp_path / "speed.json")])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and option[0] in err and "--no-envs skips" in err
    assert fake_timings == {}  # nothing measured


def test_the_help_says_repeats_time_the_environments_only(capsys):
    with pytest.raises(SystemExit) as stop:
        speed.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert stop.value.code == 0
    assert "repeats of each environment timing; the drop-test figures keep their own" in text
    assert "(default: 1,64,1024,4096)" in text and "(default: 9)" in text


def test_out_makes_its_directories_before_measuring(tmp_path, fake_timings):
    speed.main(["--out", str(tmp_path / "new" / "speed.json")])
    assert json.loads((tmp_path / "new" / "speed.json").read_text())["drop_test"] == {"batch_size": 4096}
    speed.main(["--out", str(tmp_path / "a" / "b")])
    assert {path.name for path in (tmp_path / "a" / "b").iterdir()} == {"speed.json", "speed.md"}


def test_an_out_that_cannot_be_made_is_a_usage_error(tmp_path, fake_timings, capsys):
    (tmp_path / "file").write_text("")
    with pytest.raises(SystemExit) as stop:
        speed.main(["--out", str(tmp_path / "file" / "speed.json")])
    assert stop.value.code == 2 and "--out" in capsys.readouterr().err
    assert fake_timings == {}  # refused before measuring
