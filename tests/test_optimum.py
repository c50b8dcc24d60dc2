"""The per-drop optimum of the DropTest benchmark (baselines.optimum): the shipped file against its own claims.

The file covers every drop it should; each optimum lies between the tight flat-force bound of its drop (a bound
on any strut) and every controller's peak on that drop; its stored schedule, replayed on the simulator, gives
it without bottoming; the recorded convergence check passes; the scores are 0 for passive and 100 for the
optimum.
"""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")
pytest.importorskip("control")

from tolerances import recorded_physics_rtol  # noqa: E402

from baselines.benchmark.drop_test import SUITES  # noqa: E402
from baselines.optimum import SUBSET_SIZE, normalized_scores, optima  # noqa: E402
from baselines.optimum.data import load  # noqa: E402
from baselines.optimum.generate import CHECK_DROPS  # noqa: E402
from baselines.optimum.histories import controller_histories, drop_configs, suite_named  # noqa: E402
from baselines.optimum.report import REPORTS, results_table, write_reports  # noqa: E402
from baselines.optimum.schedule import step_schedule  # noqa: E402
from baselines.optimum.solver import DropProblem  # noqa: E402
from gear_env.metrics import flat_force_bound  # noqa: E402
from gear_env.simulate import drop_tests  # noqa: E402

NAMES = [s.name for s in SUITES]
#: The convergence claims of the issue: two starts, and halving the knot spacing, within 0.3 %.
CONVERGENCE = 0.003


def _size(suite) -> int:
    return 1 if suite.num_envs == 1 else SUBSET_SIZE


@pytest.fixture(scope="module")
def configs():
    """Every scored drop's config, as the suites' envs draw them."""
    return {s.name: drop_configs(s, _size(s)) for s in SUITES}


def test_every_suite_and_drop_is_covered():
    data = load()
    assert set(data["suites"]) == set(NAMES)
    for suite in SUITES:
        best = optima(suite.name)
        record = data["suites"][suite.name]
        assert best.shape == (_size(suite),) and len(record["drops"]) == _size(suite)
        assert record.get("complete", True)
        assert record["env_id"] == suite.env_spec("DropTest").id
        assert np.all(np.isfinite(best))
    assert data["command"].startswith("python -m baselines.optimum") and data["wall_s"] > 0.0


@pytest.mark.parametrize("name", ["monte_carlo", "in_service_monte_carlo"])
def test_monte_carlo_subset_is_the_quick_suite(name):
    # Member i draws with seed + i: the first 64 of the suite's drops are the quick benchmark's 64.
    suite = suite_named(name)
    assert drop_configs(suite, 100)[:SUBSET_SIZE] == drop_configs(suite, suite.quick_num_envs)
    assert suite.quick_num_envs == SUBSET_SIZE


@pytest.mark.parametrize("name", NAMES)
def test_optimum_is_between_the_flat_force_bound_and_every_controller(name, configs):
    for config, drop in zip(configs[name], load()["suites"][name]["drops"], strict=True):
        assert drop["optimum_W"] >= flat_force_bound(config) / config.drop.weight
        assert drop["replay_error_W"] <= 1e-9  # the env and the simulator are one physics
        # A controller that bottomed is not comparable: the optimum may not bottom (on a few Monte-Carlo drops
        # every controller does, and the optimum is above their peaks).
        peaks = [c["peak_W"] for c in drop["controllers"].values() if not c["bottomed"]]
        assert drop["optimum_W"] <= min(peaks, default=np.inf)
        best = drop["controllers"][drop["best_controller"]]
        assert best["peak_W"] == drop["best_controller_peak_W"]
        assert best["bottomed"] == (not peaks)


def test_nominal_optimum_beats_passive_and_force_tracking_rerun():
    suite = suite_named("nominal")
    configs, histories = controller_histories(suite, 1, ["passive", "force_tracking"])
    best = optima("nominal")[0]
    for history in histories[0]:
        assert not history.bottomed and history.peak_ground_force_W > best
    # The optimum is a real gain over the best controller, not its replay.
    assert best < 0.995 * histories[0][1].peak_ground_force_W


@pytest.mark.parametrize("name", NAMES)
def test_stored_schedule_replays_to_its_optimum(name, configs):
    drops = load()["suites"][name]["drops"]
    areas = []
    for config, drop in zip(configs[name], drops, strict=True):
        steps = int(round(config.duration / config.time_step)) + 1
        if drop["source"] == "schedule":
            schedule = drop["schedule"]
            problem = DropProblem(config, np.array(schedule["knot_times"]), config.duration)
            areas.append(problem.areas(np.array(schedule["knot_values"])))
        else:  # a controller's history, held after its episode
            history = np.array(drop["commands"])
            areas.append(np.append(history, np.full(steps - len(history), history[-1])))
    trajectories = drop_tests(configs[name], step_schedule(np.array(areas), configs[name][0].time_step))
    for trajectory, drop in zip(trajectories, drops, strict=True):
        peak = drop["optimum_W"]
        assert not trajectory.metrics["bottomed"]
        assert trajectory.metrics["peak_ground_force_W"] == pytest.approx(peak, rel=1e-9)


def test_recorded_convergence_check():
    # What the shipped file records of its check (its recomputation, minutes of SLSQP per drop, is
    # ``python -m baselines.optimum --check``): every check drop, each within the claims, on the shipped optimum.
    checks = load()["convergence"]
    assert {(c["suite"], c["drop"]) for c in checks} == {(s, d) for s, drops in CHECK_DROPS.items() for d in drops}
    for check in checks:
        assert check["starts_difference"] < CONVERGENCE, check
        assert check["spacing_difference"] < CONVERGENCE, check
        assert not check["bottomed"]
        # The check was made against the shipped solve, not left over from an older one (convergence() reads the
        # production figure from the file it checks; the other two solves are the check's own).
        shipped = load()["suites"][check["suite"]]["drops"][check["drop"]]
        assert shipped["source"] == "schedule"
        assert check["optimum_W"] == pytest.approx(shipped["optimum_W"], rel=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_the_files_zero_is_the_benchmarks_passive(name):
    # Scores pair the live passive's peaks with the file's optima by drop: the file's own passive peaks must be
    # those, drop for drop (the physics and the Passive design reproduce bit for bit across machines).
    suite = suite_named(name)
    _, histories = controller_histories(suite, _size(suite), ["passive"])
    stored = [d["controllers"]["passive"]["peak_W"] for d in load()["suites"][name]["drops"]]
    np.testing.assert_allclose([h[0].peak_ground_force_W for h in histories], stored, rtol=1e-9)


@pytest.mark.parametrize("name", [s.name for s in SUITES if s.num_envs == 1])
def test_every_controller_run_again_is_its_record_and_no_better_than_the_optimum(name):
    # The file's own check of the optimum against its controllers holds by construction (it is their minimum):
    # run them again. Monte-Carlo drops are left to passive above (64 drops of 8 controllers is minutes).
    suite = suite_named(name)
    drop = load()["suites"][name]["drops"][0]
    _, (histories,) = controller_histories(suite, 1, list(drop["controllers"]))
    for controller, history in zip(drop["controllers"], histories, strict=True):
        stored = drop["controllers"][controller]
        assert history.peak_ground_force_W == pytest.approx(stored["peak_W"], rel=recorded_physics_rtol()), controller
        assert history.bottomed == stored["bottomed"], controller
        if not history.bottomed:
            assert history.peak_ground_force_W >= drop["optimum_W"], controller


def test_normalized_scores_run_from_passive_to_the_optimum():
    for name in ("nominal", "in_service_monte_carlo"):
        drops = load()["suites"][name]["drops"]
        passive = np.array([d["controllers"]["passive"]["peak_W"] for d in drops])
        best = optima(name)
        # Longer inputs are scored over the drops that have optima.
        np.testing.assert_array_equal(normalized_scores(name, np.append(passive, 9.0), passive), 0.0)
        np.testing.assert_allclose(normalized_scores(name, best, passive), 100.0, rtol=1e-12)
        halfway = 0.5 * (passive + best)
        np.testing.assert_allclose(normalized_scores(name, halfway, passive), 50.0, rtol=1e-9)


def test_bad_input_raises():
    with pytest.raises(ValueError, match="suite_name.*'moon'"):
        optima("moon")
    with pytest.raises(ValueError, match="suite_name.*'moon'"):
        normalized_scores("moon", [2.0], [3.0])
    with pytest.raises(ValueError, match="zero_peaks_W"):
        normalized_scores("monte_carlo", np.ones(64), np.ones(10))
    with pytest.raises(ValueError, match="peaks_W"):
        normalized_scores("monte_carlo", [], [])
    with pytest.raises(ValueError, match=r"zero_peaks_W\[0\].*not above the optimum"):
        normalized_scores("nominal", [2.0], optima("nominal"))
    # A non-finite peak is refused with its drop, not scored NaN or -inf for the statistics to trip on.
    with pytest.raises(ValueError, match=r"peaks_W\[1\] = nan W of 'monte_carlo' is not finite"):
        normalized_scores("monte_carlo", [2.0, np.nan], optima("monte_carlo") + 0.5)
    with pytest.raises(ValueError, match=r"zero_peaks_W\[0\] = inf W"):
        normalized_scores("nominal", [2.0], [np.inf])
    # fewer drops than the subset: the drops run are scored, the same as the first of the full subset
    zero = optima("monte_carlo") + 0.5
    full = normalized_scores("monte_carlo", np.full(64, 2.0), zero)
    np.testing.assert_array_equal(normalized_scores("monte_carlo", np.full(4, 2.0), zero[:4]), full[:4])


def test_docs_tables_are_generated_from_the_file(tmp_path):
    written = write_reports(load(), tmp_path, "baselines/optimum/optima.json")
    assert [p.name for p in written] == list(REPORTS)
    for path in written:
        committed = Path(__file__).parents[1] / "docs" / "results" / path.name
        assert committed.read_text() == path.read_text(), (
            "regenerate: python -m baselines.optimum --report docs/results"
        )


def test_monte_carlo_row_is_over_the_drops_some_controller_did_not_bottom():
    def drop(best, optimum, bound, bottomed):
        return {
            "best_controller": "lqr",
            "best_controller_peak_W": best,
            "optimum_W": optimum,
            "flat_force_bound_W": bound,
            "controllers": {"lqr": {"bottomed": bottomed[0]}, "passive": {"bottomed": bottomed[1]}},
            "source": "schedule",
            "replay_error_W": 0.0,
            "schedule": {"success": True, "compression_in_window": True},
        }

    # Drop 1 bottomed every controller (left out); on drop 2 one of them did not bottom (kept).
    drops = [drop(2.0, 1.8, 1.5, (False, False)), drop(9.0, 9.0, 1.0, (True, True)), drop(3.0, 2.7, 2.5, (True, False))]
    data = {"suites": {"mc": {"drops": drops}}}
    row = results_table(data).splitlines()[2]
    # Means over drops 0 and 2 only: peak 2.5, optimum 2.25, gain 10 %, bound 2.0, optimum / bound (1.2 + 1.08)/2.
    assert row == (
        "| `mc` | 2 of 3 | mean 2.5000 (best: `lqr` 2) | mean 2.2500 | mean 10.00 % (from 10.00 to 10.00 %) "
        "| mean 2.0000 | mean 1.140 |"
    )
    assert "every controller bottomed on 1 of `mc`" in results_table(data)
    with pytest.raises(ValueError, match="unfinished"):
        results_table({"suites": {"mc": {"drops": drops, "complete": False, "num_drops": 3}}})


def test_a_drop_with_no_schedule_that_does_not_bottom_has_no_optimum(monkeypatch):
    # Every controller bottomed and every SLSQP start ends bottomed: an error naming the drop (min() of nothing
    # was a bare "empty sequence" that stopped the suite's run).
    from baselines.optimum import generate
    from baselines.optimum.histories import History
    from baselines.optimum.solver import Solution
    from gear_env import presets

    config = presets.F15_DROP_TEST
    commands = np.full(int(round(config.duration / config.time_step)), config.strut.orifice_area_max)
    histories = [History("passive", commands, 3.0, True), History("lqr", commands, 2.9, True)]

    def bottoming(problem, start, **options):
        values = np.asarray(start) * np.ones(len(problem.times))
        return Solution(
            times=problem.times,
            values=values,
            peak_ground_force_W=2.5,
            max_stroke=0.36,
            bottomed=True,
            iterations=3,
            simulated=0,
            success=True,
            message="ok",
            compression_end=0.1,
            window=problem.window,
        )

    monkeypatch.setattr(generate, "solve", bottoming)
    with pytest.raises(RuntimeError, match=r"no command schedule that does not bottom .* 3\.048 m/s"):
        generate.optimize_drop(config, histories, num_knots=5)
