"""The DropTest measuring sticks: ``bound_ratio``, the normalized scores of the benchmark's rows, the multi-seed
rows and the in-service contest targets.

The benchmark runs here on small stand-in suites against a stand-in ``baselines.optimum`` whose optima are a
controller's own per-drop peaks (a fixed orifice 20 % wider than the best one, cheap to run), so the figures are
known exactly: passive scores 0, the stand-in optimum 100.
"""

import dataclasses
import json
import sys
import types

import numpy as np
import pytest

pytest.importorskip("control")
pytest.importorskip("tqdm")

from baselines import benchmark  # noqa: E402
from baselines.benchmark import drop_test as bench  # noqa: E402
from baselines.controller import AGENT_LOADERS, CONTROLLERS, make_controller, rollout  # noqa: E402
from baselines.drop_test import Passive  # noqa: E402
from baselines.optimum import scores_between  # noqa: E402
from baselines.stats import iqm  # noqa: E402
from baselines.targets import CONTEST_SUITE, contest_targets  # noqa: E402
from gear_env import presets  # noqa: E402
from gear_env.metrics import flat_force_bound  # noqa: E402

SCORE_KEYS = {"mean_normalized_score", "iqm_normalized_score", "per_drop_optimum_W", "num_scored_drops", "num_seeds"}
INTERVAL_KEYS = {"iqm_ci_low", "iqm_ci_high", "seed_mean_normalized_scores"}


def test_bound_ratio_of_the_nominal_passive_drop(passive_drop):
    m = passive_drop.metrics
    bound = flat_force_bound(presets.F15_DROP_TEST)
    assert bound / m["weight"] == pytest.approx(2.285, abs=5e-4)  # MODEL.md section 3
    assert m["bound_ratio"] == m["peak_ground_force"] / bound
    assert m["bound_ratio"] == pytest.approx(2.960 / 2.285, abs=1e-3)
    # The tight bound sits above the loose floor: the ratio to it is the smaller.
    assert 1.0 < m["bound_ratio"] < m["ideal_ratio"]


def test_suite_optima_is_none_without_the_module_its_data_or_a_known_suite(monkeypatch):
    module = types.ModuleType("baselines.optimum")
    module.optima = lambda suite_name: np.ones(1)
    monkeypatch.setitem(sys.modules, "baselines.optimum", module)
    assert bench.suite_optima("nominal") == np.ones(1)
    assert bench.suite_optima("my_suite") is None  # a suite the benchmark does not define has no optima

    def no_file(suite_name):
        raise FileNotFoundError("optima.json")

    module.optima = no_file
    assert bench.suite_optima("nominal") is None
    monkeypatch.setitem(sys.modules, "baselines.optimum", None)  # the module not there: importing it fails
    assert bench.suite_optima("nominal") is None


# The benchmark on stand-in suites --------------------------------------------------------------------------

#: Drops of the stand-in in-service Monte-Carlo suite, and how many of its first ones have optima.
NUM_DROPS, NUM_OPTIMA = 6, 4


def _suites():
    """The nominal drop (1 optimum), the FAR 25 limit drop (none) and a small in-service Monte-Carlo suite."""
    by_name = {s.name: s for s in bench.SUITES}
    small = dataclasses.replace(by_name[CONTEST_SUITE], num_envs=NUM_DROPS, quick_num_envs=NUM_DROPS)
    return [by_name["nominal"], by_name["far25_limit"], small]


class WiderOrifice(Passive):
    """The stand-in optimum: a fixed orifice 20 % wider than the best one."""

    name = "wider_orifice"

    def __init__(self, config, scales=None):
        super().__init__(config, scales)
        self.area *= 1.2


def _peaks(suite, name, count):
    env = bench.make_env(suite, count)
    controller = make_controller("DropTest", name, suite.design, **bench.calibration(suite))
    metrics, _ = rollout(env, controller, seed=suite.seed)
    return np.array([m["peak_ground_force_W"] for m in metrics])


def _stand_in_optimum(suites):
    """A ``baselines.optimum`` whose optima are the wider orifice's peaks on the first drops of each suite."""
    counts = {"nominal": 1, CONTEST_SUITE: NUM_OPTIMA}
    optima = {s.name: _peaks(s, WiderOrifice.name, counts[s.name]) for s in suites if s.name in counts}
    module = types.ModuleType("baselines.optimum")
    module.optima = lambda suite_name: optima.get(suite_name)

    def normalized_scores(suite_name, peaks_W, zero_peaks_W):
        # The real scoring, its checks included, against the stand-in optima.
        return scores_between(peaks_W, zero_peaks_W, optima[suite_name], suite_name)

    module.normalized_scores = normalized_scores
    return module, optima


def _with_seeds(factory, seeds):
    """``factory`` carrying ``seed_factories`` (a fresh function: the registered classes stay as they are)."""

    def seeded(*args, **kwargs):
        return factory(*args, **kwargs)

    seeded.seed_factories = seeds
    return seeded


@pytest.fixture(scope="module")
def scored(tmp_path_factory):
    """The benchmark on the stand-in suites: passive, the wider orifice, a classical controller with three seeds
    (passive, the wider orifice twice) and an agent with the same seeds; its rows and targets."""
    monkeypatch = pytest.MonkeyPatch()
    table = CONTROLLERS["DropTest"]
    monkeypatch.setitem(table, WiderOrifice.name, WiderOrifice)
    suites = _suites()
    module, optima = _stand_in_optimum(suites)
    monkeypatch.setitem(sys.modules, "baselines.optimum", module)
    monkeypatch.setattr(bench.BENCH, "suites", suites)
    seeds = [Passive, WiderOrifice, WiderOrifice]
    monkeypatch.setitem(table, "multi_seed", _with_seeds(WiderOrifice, seeds))

    def loader(name):
        return lambda env_name, config, **calibration: make_controller(env_name, name, config, **calibration)

    agent_seeds = [loader("passive"), loader(WiderOrifice.name), loader(WiderOrifice.name)]
    monkeypatch.setitem(AGENT_LOADERS, "stand_in", _with_seeds(loader(WiderOrifice.name), agent_seeds))
    out = tmp_path_factory.mktemp("scores")
    names = ["passive", WiderOrifice.name, "multi_seed", "agent:stand_in"]
    result = benchmark.run(["DropTest"], names, out=out, plots=False, progress=False)
    monkeypatch.undo()
    rows = {(r["suite"], r["controller"]): r for r in json.loads((out / "results.json").read_text())}
    return rows, result, optima, out


def test_bound_ratio_in_the_rows(scored):
    rows, *_ = scored
    row = rows["nominal", "passive"]
    bound_W = flat_force_bound(presets.F15_DROP_TEST) / presets.F15_DROP_TEST.drop.weight
    assert row["mean_bound_ratio"] == pytest.approx(row["mean_peak_ground_force_W"] / bound_W, rel=1e-12)
    for row in rows.values():
        assert 1.0 < row["mean_bound_ratio"] < row["mean_ideal_ratio"]


def test_passive_scores_zero_and_the_optimum_one_hundred(scored):
    rows, _, optima, _ = scored
    for suite in ("nominal", CONTEST_SUITE):
        passive, optimum = rows[suite, "passive"], rows[suite, WiderOrifice.name]
        assert passive["mean_normalized_score"] == passive["iqm_normalized_score"] == 0.0
        assert optimum["mean_normalized_score"] == optimum["iqm_normalized_score"] == 100.0
        for row in (passive, optimum):
            assert row["per_drop_optimum_W"] == pytest.approx(float(np.mean(optima[suite])), rel=1e-15)
            assert row["num_seeds"] == 1 and not INTERVAL_KEYS & set(row)
    # A Monte-Carlo suite is scored on its first drops with optima, and only those.
    assert rows[CONTEST_SUITE, "passive"]["num_scored_drops"] == NUM_OPTIMA
    assert rows[CONTEST_SUITE, "passive"]["num_drops"] == NUM_DROPS


def test_rows_of_a_suite_without_optima_have_no_score_keys(scored):
    rows, *_ = scored
    for name in ("passive", WiderOrifice.name, "multi_seed", "agent:stand_in"):
        assert not (SCORE_KEYS | INTERVAL_KEYS) & set(rows["far25_limit", name])


@pytest.mark.parametrize("name", ["multi_seed", "agent:stand_in"])
def test_multi_seed_rows_carry_the_seeds_statistics(scored, name):
    rows, *_ = scored
    for suite, drops in (("nominal", 1), (CONTEST_SUITE, NUM_OPTIMA)):
        row = rows[suite, name]
        # The seeds are passive (0 on every drop) and the wider orifice twice (100): the seeds' runs, batched on
        # the first drops only, give the same peaks as the full suite's batch.
        assert row["num_seeds"] == 3 and row["num_scored_drops"] == drops
        assert row["seed_mean_normalized_scores"] == [0.0, 100.0, 100.0]
        assert row["mean_normalized_score"] == pytest.approx(200.0 / 3.0, rel=1e-12)
        assert row["iqm_normalized_score"] == iqm([0.0] * drops + [100.0] * 2 * drops)
        assert row["iqm_ci_low"] <= row["iqm_normalized_score"] <= row["iqm_ci_high"]
        assert 0.0 <= row["iqm_ci_low"] < row["iqm_ci_high"] <= 100.0
    # The row's other figures are its registered factory's run: the wider orifice's.
    row, own = rows[CONTEST_SUITE, name], rows[CONTEST_SUITE, WiderOrifice.name]
    assert row["mean_peak_ground_force_W"] == own["mean_peak_ground_force_W"]


def test_score_columns_in_the_tables(scored):
    rows, _, _, out = scored
    text = (out / "DropTest.md").read_text()
    for header in ("peak/bound", "score", "IQM score"):
        assert f" {header} |" in text
    table = {(r["suite"], r["controller"]): r for r in benchmark.report.read_table(text)}
    assert table["nominal", "passive"]["score"] == "0.0" and table["nominal", WiderOrifice.name]["IQM score"] == "100.0"
    assert table["far25_limit", "passive"]["score"] == "-"


def test_the_run_checks_the_contest_targets(scored):
    rows, result, _, _ = scored
    agent, robust = (t for t in result["targets"] if t.suite == CONTEST_SUITE)
    # The agent's seeds score 83.3 by IQM against the wider orifice's 100: the target fails, with its numbers.
    assert not agent.holds and agent.controller == "agent:stand_in" and "-16.7 points" in agent.detail
    assert not robust.holds and robust.detail == "not evaluated: no scored row of a robust design"


# The contest targets on synthetic rows ---------------------------------------------------------------------


def _row(controller, score, low=None, high=None, suite=CONTEST_SUITE, seeds=5):
    row = {"env": "DropTest", "suite": suite, "controller": controller, "iqm_normalized_score": score}
    if low is not None:
        row.update(iqm_ci_low=low, iqm_ci_high=high, num_seeds=seeds)
    return row


def _verdicts(rows):
    return [(t.controller, t.holds) for t in contest_targets(rows)]


def test_contest_targets_hold_and_fail_by_their_numbers():
    classical = [_row("passive", 0.0), _row("force_tracking", 40.0), _row("lqr_kalman", 55.0)]
    # The agent 12 points above the best classical (lqr_kalman, 55), its interval above 55; robust 55 > 40.
    assert _verdicts([*classical, _row("agent:sac", 67.0, 58.0, 72.0), _row("agent:ppo", 30.0, 20.0, 40.0)]) == [
        ("agent:sac", True),
        ("lqr_kalman", True),
    ]
    # 12 points above, but the interval reaches down to the classical score.
    assert _verdicts([*classical, _row("agent:sac", 67.0, 54.0, 72.0)])[0] == ("agent:sac", False)
    # The interval clear of it, but only 9 points above.
    assert _verdicts([*classical, _row("agent:sac", 64.0, 58.0, 70.0)])[0] == ("agent:sac", False)
    # One seed: no interval, the target is not met.
    (one, _) = contest_targets([*classical, _row("agent:sac", 90.0)])
    assert not one.holds and one.detail.endswith("no interval (one seed)")
    # Four seeds: an interval, clear of the classical score, but fewer seeds than the contest asks for.
    (four, _) = contest_targets([*classical, _row("agent:sac", 67.0, 58.0, 72.0, seeds=4)])
    assert not four.holds and four.detail.endswith("4 seeds (at least 5 needed)")
    # The robust design below the best v0-designed law.
    weak = [_row("passive", 0.0), _row("force_tracking", 60.0), _row("lqr_kalman", 55.0)]
    assert _verdicts(weak)[1] == ("lqr_kalman", False)


def test_contest_targets_say_what_is_missing():
    assert contest_targets([_row("passive", 0.0, suite="monte_carlo")]) == []  # the suite did not run
    agent, robust = contest_targets([{"env": "DropTest", "suite": CONTEST_SUITE, "controller": "passive"}])
    assert not agent.holds and agent.detail == "not evaluated: no scored row of an agent"
    assert not robust.holds and robust.detail == "not evaluated: no scored row of a robust design"
    _, robust = contest_targets([_row("lqr_kalman", 50.0)])
    assert robust.detail == "not evaluated: no scored row of a v0-designed law"
