"""The fleet load spectrum (``baselines.campaign``): its distribution, its statistics and its Ray runs.

The Ray tests share one local Ray of two CPUs (a module fixture) and small campaigns: 16 blocks of 256
landings (the threaded kernels' batch sizes), episodes cut at 0.15 s (``max_episode_steps``) so that a
block takes well under a second; ``DropTest-v1``'s campaigns, about three times slower a step, are 16
blocks of 64.
"""

import json
import math

import numpy as np
import pytest

pytest.importorskip("control")  # the controllers' design
pytest.importorskip("scipy")

from baselines.campaign import (  # noqa: E402
    FLEET_V0,
    FLEET_V1,
    LEVELS,
    Condition,
    FailOnce,
    FleetDistribution,
    LogNormal,
    TruncatedNormal,
    Uniform,
    exceedance_curve,
    exceedance_quantile,
    quantiles,
)
from baselines.campaign import report as campaign_report  # noqa: E402
from baselines.campaign.runner import IN_SERVICE_METRICS, METRICS, CampaignJob  # noqa: E402
from gear_env import units  # noqa: E402

LANDINGS, BLOCK = 4096, 256  # 16 blocks
SHORT = {"max_episode_steps": 150}
V1 = "gear_env/DropTest-v1"
V1_LANDINGS, V1_BLOCK = 1024, 64  # 16 blocks


# The distribution ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: LogNormal(0.5, 0.0, 0.0, 3.0), "LogNormal.sigma"),
        (lambda: LogNormal(-0.5, 0.3, 0.0, 3.0), "LogNormal.median"),
        (lambda: LogNormal(0.5, 0.3, -1.0, 3.0), "LogNormal.low"),
        (lambda: LogNormal(0.5, 0.3, 0.0, math.inf), "LogNormal.high"),
        (lambda: LogNormal(0.5, 0.3, 3.0, 1.0), "LogNormal.low"),
        (lambda: TruncatedNormal(0.9, -0.05, 0.75, 1.0), "TruncatedNormal.sd"),
        (lambda: TruncatedNormal(math.nan, 0.05, 0.75, 1.0), "TruncatedNormal.mean"),
        (lambda: TruncatedNormal(0.9, 0.05, 1.0, 0.75), "TruncatedNormal.low"),
        (lambda: Uniform("0", 1.0), "Uniform.low"),
        (lambda: Uniform(1.0, 1.0), "Uniform.low"),
        (lambda: Condition("", Uniform(0.0, 1.0)), "Condition.knob"),
        (lambda: Condition("sink_rate", (0.0, 1.0)), "Condition.law"),
        (lambda: Condition("sink_rate", Uniform(0.0, 1.0), units=3), "Condition.units"),
        (lambda: FleetDistribution("", FLEET_V0.conditions), "FleetDistribution.name"),
        (lambda: FleetDistribution("x", ()), "FleetDistribution.conditions"),
        (lambda: FleetDistribution("x", FLEET_V0.conditions[:1] * 2), "repeat the knob"),
        (lambda: FleetDistribution("x", (Uniform(0.0, 1.0),)), "FleetDistribution.conditions"),
    ],
)
def test_every_parameter_is_validated_where_it_is_made(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_draws_are_seeded_per_block_in_the_support():
    a = FLEET_V0.draw(7, 3, 1000)
    assert set(a) == {"sink_rate", "sprung_mass", "lift_ratio"}
    again = FLEET_V0.draw(7, 3, 1000)
    for knob, values in a.items():
        assert values.shape == (1000,) and values.dtype == np.float64
        assert np.array_equal(values, again[knob])  # the same block, the same numbers
        low, high = next(c.support for c in FLEET_V0.conditions if c.knob == knob)
        assert (values >= low).all() and (values <= high).all()
        assert not np.array_equal(values, FLEET_V0.draw(7, 4, 1000)[knob])  # another block
        assert not np.array_equal(values, FLEET_V0.draw(8, 3, 1000)[knob])  # another seed
    with pytest.raises(ValueError, match="size"):
        FLEET_V0.draw(0, 0, 0)
    with pytest.raises(ValueError, match="seed"):
        FLEET_V0.draw(-1, 0, 10)


def test_a_truncation_window_far_in_either_tail_keeps_its_shape():
    # A window 9 to 10 standard deviations above the mean collapsed onto its top (Φ rounds to 1 there); it is
    # now the mirror image of the window as far below, and one with no probability at all is an error.
    u = np.linspace(0.0, 0.999, 7)
    high, low = TruncatedNormal(0.0, 1.0, 9.0, 10.0).ppf(u), TruncatedNormal(0.0, 1.0, -10.0, -9.0).ppf(1.0 - u)
    np.testing.assert_allclose(high, -low, rtol=1e-9)
    assert high[0] == 9.0 and np.all(np.diff(high) > 0.0) and high[-1] < 10.0
    # The mean of the normal truncated to [9, 10] is φ(9)/Φ(−9), about 9.11 (the inverse Mills ratio).
    assert TruncatedNormal(0.0, 1.0, 9.0, 10.0).ppf(np.linspace(0.0005, 0.9995, 1000)).mean() == pytest.approx(
        9.1, abs=0.02
    )
    far = LogNormal(1.0, 0.1, 3.0, 4.0).ppf(u)
    assert far[0] == pytest.approx(3.0, rel=1e-12) and np.all(np.diff(far) > 0.0) and far[-1] < 4.0
    with pytest.raises(ValueError, match="no probability"):
        TruncatedNormal(0.0, 1.0, 40.0, 41.0).ppf(u)


def test_appending_a_condition_leaves_the_earlier_draws_unchanged():
    wider = FleetDistribution("v1-like", FLEET_V0.conditions + (Condition("temperature", Uniform(250.0, 320.0)),))
    old, new = FLEET_V0.draw(0, 5, 500), wider.draw(0, 5, 500)
    for knob in old:
        assert np.array_equal(old[knob], new[knob])
    assert new["temperature"].min() >= 250.0


def test_the_sink_rate_law_is_the_documented_one():
    sink = next(c.law for c in FLEET_V0.conditions if c.knob == "sink_rate")
    # NACA Report 1214: 4.7 ft/s equalled or exceeded once per 1,000 (gusty) landings.
    assert units.to_ft_per_s(sink.exceeded_once_in(1e3)) == pytest.approx(4.7, abs=0.05)
    for landings, ft_s in ((1e4, 5.9), (1e5, 7.1), (1e6, 8.4)):  # the module's figures
        assert units.to_ft_per_s(sink.exceeded_once_in(landings)) == pytest.approx(ft_s, abs=0.05)
    draws = np.concatenate([FLEET_V0.draw(0, b, 4000)["sink_rate"] for b in range(50)])
    assert units.to_ft_per_s(draws.mean()) == pytest.approx(1.70, abs=0.02)
    assert units.to_ft_per_s(np.quantile(draws, 1 - 1e-3)) == pytest.approx(4.7, rel=0.05)
    mass = np.concatenate([FLEET_V0.draw(0, b, 4000)["sprung_mass"] for b in range(5)])
    assert mass.mean() == pytest.approx(0.9, abs=0.005)


def test_the_v1_fleet_is_v0s_and_the_documented_in_service_laws():
    from scipy import stats

    in_service = ("ambient_temperature", "horizontal_speed", "oil_deficit", "valve_time_constant")
    assert FLEET_V1.knobs == FLEET_V0.knobs + in_service
    assert FLEET_V1.conditions[:3] == FLEET_V0.conditions
    draws = [FLEET_V1.draw(0, b, 4000) for b in range(5)]
    for b, drawn in enumerate(draws):  # a v1 landing has the v0 landing's sink rate, mass and lift
        for knob, values in FLEET_V0.draw(0, b, 4000).items():
            assert np.array_equal(drawn[knob], values)
    drawn = {knob: np.concatenate([d[knob] for d in draws]) for knob in FLEET_V1.knobs}
    documented = {  # the module's table: law, parameters, bounds
        "ambient_temperature": (TruncatedNormal(288.15, 12.0, 233.15, 323.15), "K"),
        "horizontal_speed": (TruncatedNormal(60.0, 4.0, 50.0, 75.0), "m/s"),
        "oil_deficit": (Uniform(0.0, 0.05), "× extended gas volume"),
        "valve_time_constant": (Uniform(0.0015, 0.004), "s"),
    }
    for condition in FLEET_V1.conditions[3:]:
        law, unit = documented[condition.knob]
        assert (condition.law, condition.units) == (law, unit) and "chosen" in condition.source
        values = drawn[condition.knob]
        assert (values >= law.low).all() and (values <= law.high).all(), condition.knob
        if isinstance(law, Uniform):
            reference = stats.uniform(law.low, law.high - law.low)
        else:
            a, b = (law.low - law.mean) / law.sd, (law.high - law.mean) / law.sd
            reference = stats.truncnorm(a, b, loc=law.mean, scale=law.sd)
        # 20,000 draws: the mean within 4 standard errors, the distribution by Kolmogorov-Smirnov.
        assert abs(values.mean() - reference.mean()) < 4 * reference.std() / math.sqrt(values.size), condition.knob
        assert stats.kstest(values, reference.cdf).pvalue > 1e-3, condition.knob
    # The tails the module quotes: -40 °C and +50 °C are 4.6 and 2.9 standard deviations from the ISA day.
    temperature = documented["ambient_temperature"][0]
    assert stats.norm.cdf((233.15 - 288.15) / temperature.sd) == pytest.approx(2.3e-6, rel=0.05)
    assert stats.norm.sf((323.15 - 288.15) / temperature.sd) == pytest.approx(1.8e-3, rel=0.05)


def test_a_v1_campaign_designs_on_the_laboratory_drop_as_the_in_service_suites():
    from baselines.benchmark.drop_test import SUITES
    from gear_env import presets

    suite = CampaignJob.build(V1, "force_tracking", FLEET_V1, 0, 16).suite()
    in_service = next(s for s in SUITES if s.name == "in_service_monte_carlo")
    assert suite.config is presets.F15_IN_SERVICE_DROP is in_service.config
    assert suite.design is presets.F15_DROP_TEST is in_service.design
    assert suite.env_spec("DropTest").id == V1
    v0 = CampaignJob.build("gear_env/DropTest-v0", "force_tracking", FLEET_V0, 0, 16).suite()
    assert v0.design is v0.config is presets.F15_DROP_TEST


def test_pinned_v1_members_get_their_own_landings_sensors():
    """Member i's episode is the single env's reset(seed=seeds[i], options=pins[i]): its sensor key and biases
    (and so its noisy first observation) come from its own seed, not from its block."""
    import gymnasium as gym

    from baselines.campaign import PinnedConditions

    drawn = FLEET_V1.draw(0, 0, 3)
    ranges = CampaignJob.build(V1, "force_tracking", FLEET_V1, 0, 3).ranges
    env = gym.make_vec(V1, num_envs=3, vectorization_mode="vector_entry_point", **ranges)
    core = env.unwrapped.core
    pins = [{knob: float(values[i] * core.knob_unit(knob)) for knob, values in drawn.items()} for i in range(3)]
    seeds = [7, 2**32 + 7, 11]
    obs, _ = PinnedConditions(env, pins, seeds).reset(seed=123)
    keys = core._bank.key.copy()
    assert len(set(keys.tolist())) == 3
    for i in range(3):
        single = gym.make(V1, **ranges).unwrapped
        single_obs, _ = single.reset(seed=seeds[i], options=pins[i])
        assert single.core._bank.key[0] == keys[i]
        assert np.array_equal(single.core._bank.bias[0], core._bank.bias[i])
        assert single_obs.tobytes() == obs[i].tobytes()
        assert core.configs[i].config == single.core.configs[0].config
    env.close()


def test_a_knob_the_environment_lacks_is_rejected():
    wider = FleetDistribution("v1-like", FLEET_V0.conditions + (Condition("temperature", Uniform(250.0, 320.0)),))
    with pytest.raises(ValueError, match="temperature"):
        CampaignJob.build("gear_env/DropTest-v0", "force_tracking", wider, 0, 16)
    with pytest.raises(ValueError, match="sink_rate_range"):
        CampaignJob.build(
            "gear_env/DropTest-v0", "force_tracking", FLEET_V0, 0, 16, env_kwargs={"sink_rate_range": (0, 1)}
        )


@pytest.mark.parametrize(
    ("env", "distribution", "keyword"),
    [
        ("gear_env/DropTest-v0", FLEET_V0, "friction_coefficient_range"),
        ("gear_env/DropTest-v0", FLEET_V0, "extended_pressure_scale_range"),
        (V1, FLEET_V1, "friction_coefficient_range"),
    ],
)
def test_a_range_for_a_knob_the_distribution_does_not_draw_is_rejected(env, distribution, keyword):
    # It was accepted, then refused by PinnedConditions (a randomized knob left unpinned) in every task.
    with pytest.raises(ValueError, match=f"env_kwargs must not set \\['{keyword}'\\]"):
        CampaignJob.build(env, "force_tracking", distribution, 0, 16, env_kwargs={keyword: (0.9, 1.0)})


# The statistics -------------------------------------------------------------------------------


def _check_curve(curve, loads):
    loads = np.asarray(loads)
    n = loads.size
    pairs = np.array(curve)
    assert pairs.shape[1] == 2
    assert pairs[0].tolist() == [loads.max(), n]  # the largest load: once in n landings
    assert pairs[-1].tolist() == [loads.min(), 1.0]  # every landing reaches the smallest
    assert (np.diff(pairs[:, 0]) <= 0).all(), "loads must not increase down the curve"
    assert (np.diff(pairs[:, 1]) < 0).all(), "landings per exceedance must fall strictly"
    for load, per in pairs:
        k = round(n / per)
        assert np.count_nonzero(loads >= load) >= k > np.count_nonzero(loads > load)


def test_the_exceedance_curve_counts_exceedances():
    rng = np.random.default_rng(1)
    loads = rng.weibull(1.5, 100_000)
    curve = exceedance_curve(loads)
    assert 200 <= len(curve) <= 302
    _check_curve(curve, loads)
    small = rng.normal(size=7)
    assert len(exceedance_curve(small)) == 7  # every rank
    _check_curve(exceedance_curve(small), small)
    with pytest.raises(ValueError, match="finite"):
        exceedance_curve([1.0, math.nan])


def test_the_exact_bootstrap_is_the_resampling_bootstrap():
    rng = np.random.default_rng(2)
    loads = rng.exponential(size=2000)
    q = exceedance_quantile(loads, 0.01)  # k = 20: the 20th largest
    x = np.sort(loads)[::-1]
    assert q["value"] == x[19]
    resampled = rng.choice(loads, size=(4000, loads.size))
    kth = -np.partition(-resampled, 19, axis=1)[:, 19]
    low, high = np.quantile(kth, [0.025, 0.975])
    # The same order statistics, within a rank of resampling noise.
    rank = {v: i for i, v in enumerate(x)}
    assert abs(rank[q["low"]] - np.searchsorted(-x, -low)) <= 2
    assert abs(rank[q["high"]] - np.searchsorted(-x, -high)) <= 2
    assert q["low"] < q["value"] < q["high"]


def test_the_interval_covers_a_known_quantile():
    rng = np.random.default_rng(3)
    loads = rng.exponential(size=200_000)
    q = exceedance_quantile(loads, 1e-4)  # k = 20
    assert q["low"] <= math.log(1e4) <= q["high"]
    assert q["low"] < q["value"] < q["high"]


def test_levels_a_run_is_too_small_for_are_null():
    loads = np.random.default_rng(4).exponential(size=100_000)
    result = quantiles(loads)
    assert set(result) == {"1e-3", "1e-4", "1e-5", "1e-6"} == set(LEVELS)
    assert result["1e-3"]["value"] is not None and result["1e-4"]["value"] is not None  # 10 exceedances expected
    assert result["1e-5"] == result["1e-6"] == {"value": None, "low": None, "high": None}
    assert quantiles(loads[:99_999])["1e-4"]["value"] is None


def test_the_report_of_a_large_campaign():
    rng = np.random.default_rng(5)
    n = 100_000
    per = {
        "landing": np.arange(n),
        "peak_ground_force_W": 1.0 + rng.exponential(0.1, n),
        "bottomed": rng.random(n) < 0.01,
    }
    info = dict(controller="c", env="gear_env/DropTest-v0", seed=0, distribution=FLEET_V0, block_size=4000, blocks=25)
    info.update(simulated_landings=n, shards=25, cpus_per_task=1.0, ray={}, wall_time_s=10.0)
    summary = campaign_report.summarize({"per_landing": per, "info": info}, "cmd", cpu="a CPU")
    level = summary["quantiles"]["1e-4"]
    assert level["low"] < level["value"] < level["high"]
    assert summary["bottoming_rate"] == per["bottomed"].mean() and summary["wall_time_per_million_s"] == 100.0
    table = campaign_report.format_markdown(summary)
    assert f"| 10⁴ landings | 10 | {level['value']:.4f} | {level['low']:.4f} – {level['high']:.4f} |" in table
    assert "| 10⁵ landings | 1 | n/a | n/a (needs ≥ 1,000,000 landings) |" in table
    assert "on " + summary["date"] + ", a CPU." in table.splitlines()[0]


# Campaigns on a local Ray ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    if ray.is_initialized():  # another module's Ray, left running: use it, leave it
        yield ray
        return
    # address="local": a new Ray, not the cluster that /tmp/ray/ray_current_cluster names (a bare init joins it)
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="warning")
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def campaigns(local_ray):
    """Campaigns by shard count, run once for the module."""
    from baselines.campaign import run

    cache = {}

    def get(shards):
        if shards not in cache:
            cache[shards] = run(landings=LANDINGS, block_size=BLOCK, shards=shards, env_kwargs=SHORT, progress=False)
        return cache[shards]

    return get


def _same(a: dict, b: dict):
    assert list(a) == list(b)
    for key in a:
        assert a[key].dtype == b[key].dtype and a[key].tobytes() == b[key].tobytes(), key


def _knob_units(env: str) -> dict:
    """The SI unit of each knob whose draw is not in SI (the others': 1)."""
    from gear_env import presets

    if env == V1:
        config = presets.F15_IN_SERVICE_DROP
        return {"sprung_mass": config.drop.sprung_mass, "oil_deficit": config.strut.extended_volume}
    return {"sprung_mass": presets.F15_DROP_TEST.drop.sprung_mass}


def _each_landing_once(per: dict, env: str, distribution, block: int, landings: int, seed: int = 0):
    """Every landing once, in order (the indices come from the blocks' tasks, not from the driver), and every
    block's rows holding that block's draws: a block lost, repeated or out of place fails both."""
    assert per["landing"].dtype == np.int64 and per["landing"].tolist() == list(range(landings))
    units = _knob_units(env)
    for b in range(math.ceil(landings / block)):
        rows = slice(b * block, min((b + 1) * block, landings))
        for knob, values in distribution.draw(seed, b, block).items():
            expected = (values * units.get(knob, 1.0))[: rows.stop - rows.start]
            assert np.array_equal(per[knob][rows], expected), f"block {b}, {knob}"


def test_sharding_does_not_change_a_bit(campaigns):
    reference = campaigns(16)["per_landing"]
    _each_landing_once(reference, "gear_env/DropTest-v0", FLEET_V0, BLOCK, LANDINGS)
    assert np.isfinite(reference["peak_ground_force_W"]).all() and (reference["peak_ground_force_W"] > 0).all()
    for shards in (1, 4):
        _same(campaigns(shards)["per_landing"], reference)


def _moved(per: dict, block: int, source: int, target: int) -> dict:
    """``per`` with block ``source``'s rows also in block ``target``'s place (a block lost, another repeated)."""
    out = {key: values.copy() for key, values in per.items()}
    for values in out.values():
        values[target * block : (target + 1) * block] = values[source * block : (source + 1) * block]
    return out


@pytest.mark.parametrize(("source", "target"), [(2, 3), (3, 2), (15, 0)])
def test_the_landing_check_fails_on_a_lost_or_repeated_block(campaigns, source, target):
    # What _each_landing_once guards against: were the driver to keep a block twice in place of another.
    per = campaigns(16)["per_landing"]
    with pytest.raises(AssertionError):
        _each_landing_once(_moved(per, BLOCK, source, target), "gear_env/DropTest-v0", FLEET_V0, BLOCK, LANDINGS)
    moved = _moved(per, BLOCK, source, target)
    moved["landing"] = per["landing"]  # even with the indices right, the conditions show it
    with pytest.raises(AssertionError, match=f"block {target}"):
        _each_landing_once(moved, "gear_env/DropTest-v0", FLEET_V0, BLOCK, LANDINGS)


def test_a_landing_does_not_depend_on_the_campaign_size(campaigns, local_ray):
    from baselines.campaign import run

    fewer = run(landings=600, block_size=BLOCK, env_kwargs=SHORT, progress=False)["per_landing"]
    _each_landing_once(fewer, "gear_env/DropTest-v0", FLEET_V0, BLOCK, 600)
    reference = campaigns(16)["per_landing"]
    _same(fewer, {key: values[:600] for key, values in reference.items()})


def test_the_conditions_are_the_distributions_draws(campaigns):
    per = campaigns(16)["per_landing"]
    drawn = FLEET_V0.draw(0, 5, BLOCK)
    block = slice(5 * BLOCK, 6 * BLOCK)
    assert np.array_equal(per["sink_rate"][block], drawn["sink_rate"])
    assert np.array_equal(per["lift_ratio"][block], drawn["lift_ratio"])
    nominal = campaigns(16)["info"]["distribution"]
    assert nominal is FLEET_V0
    from gear_env import presets

    assert np.array_equal(per["sprung_mass"][block], drawn["sprung_mass"] * presets.F15_DROP_TEST.drop.sprung_mass)


def test_a_failed_task_is_retried_and_counted_once(campaigns, local_ray, tmp_path):
    from baselines.campaign import run

    hook = FailOnce(str(tmp_path), raise_blocks=(3,), exit_blocks=(9,))
    failed = run(landings=LANDINGS, block_size=BLOCK, shards=16, env_kwargs=SHORT, progress=False, fail_once=hook)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["block-3", "block-9"]  # both first attempts failed
    _each_landing_once(failed["per_landing"], "gear_env/DropTest-v0", FLEET_V0, BLOCK, LANDINGS)
    _same(failed["per_landing"], campaigns(16)["per_landing"])


@pytest.fixture(scope="module")
def campaigns_v1(local_ray):
    """DropTest-v1 campaigns (sensors on) by shard count, run once for the module."""
    from baselines.campaign import run

    cache = {}

    def get(shards):
        if shards not in cache:
            cache[shards] = run(
                env=V1, landings=V1_LANDINGS, block_size=V1_BLOCK, shards=shards, env_kwargs=SHORT, progress=False
            )
        return cache[shards]

    return get


def test_v1_sharding_does_not_change_a_bit(campaigns_v1):
    reference = campaigns_v1(16)["per_landing"]
    _each_landing_once(reference, V1, FLEET_V1, V1_BLOCK, V1_LANDINGS)
    for key in ("peak_ground_force_W", "peak_drag_force_W"):
        assert np.isfinite(reference[key]).all() and (reference[key] > 0).all(), key
    for shards in (1, 4):
        _same(campaigns_v1(shards)["per_landing"], reference)


def test_a_v1_failed_task_is_retried_and_counted_once(campaigns_v1, local_ray, tmp_path):
    from baselines.campaign import run

    hook = FailOnce(str(tmp_path), raise_blocks=(2,), exit_blocks=(13,))
    failed = run(
        env=V1,
        landings=V1_LANDINGS,
        block_size=V1_BLOCK,
        shards=16,
        env_kwargs=SHORT,
        progress=False,
        fail_once=hook,
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["block-13", "block-2"]
    _each_landing_once(failed["per_landing"], V1, FLEET_V1, V1_BLOCK, V1_LANDINGS)
    _same(failed["per_landing"], campaigns_v1(16)["per_landing"])


def test_the_v1_files_carry_the_in_service_conditions(campaigns_v1, tmp_path):
    from gear_env import presets

    result = campaigns_v1(16)
    per = result["per_landing"]
    in_service = ["ambient_temperature", "horizontal_speed", "oil_deficit", "valve_time_constant"]
    block = slice(5 * V1_BLOCK, 6 * V1_BLOCK)
    drawn = FLEET_V1.draw(0, 5, V1_BLOCK)
    unit = {"sprung_mass": presets.F15_IN_SERVICE_DROP.drop.sprung_mass}
    unit["oil_deficit"] = presets.F15_IN_SERVICE_DROP.strut.extended_volume
    for knob in FLEET_V1.knobs:  # pinned in SI: the draw times the knob's unit
        assert np.array_equal(per[knob][block], drawn[knob] * unit.get(knob, 1.0)), knob
    campaign_report.write(tmp_path, result, "python -m baselines.campaign --env gear_env/DropTest-v1", plots=False)
    data = json.loads((tmp_path / "spectrum.json").read_text())
    assert data["env"] == V1 and data["landings"] == V1_LANDINGS
    assert [c["knob"] for c in data["distribution"]["conditions"]] == list(FLEET_V1.knobs)
    saved = np.load(tmp_path / "per_landing.npz")
    assert saved.files == ["landing", *FLEET_V1.knobs, *METRICS, *IN_SERVICE_METRICS]
    _same({k: saved[k] for k in saved.files}, per)
    # The sensors are on (the v1 default): the same block with them off has the same conditions, other peaks.
    from baselines.campaign.runner import simulate_block

    quiet = {**SHORT, "sensor_noise_scale": 0.0, "sensor_bias_scale": 0.0}
    job = CampaignJob.build(V1, "force_tracking", FLEET_V1, 0, V1_BLOCK, env_kwargs=quiet)
    ideal = simulate_block(job, 5)
    for knob in in_service:
        assert np.array_equal(ideal[knob], per[knob][block])
    changed = ideal["peak_ground_force_W"] != per["peak_ground_force_W"][block]
    assert changed.mean() > 0.9


def test_a_task_that_keeps_failing_fails_the_run(local_ray, tmp_path):
    from baselines.campaign import run

    hook = FailOnce(str(tmp_path), raise_blocks=(0,))
    with pytest.raises(Exception, match="injected failure of block 0"):
        run(landings=BLOCK, block_size=BLOCK, env_kwargs=SHORT, progress=False, fail_once=hook, max_retries=0)


def test_spectrum_json_schema(campaigns, tmp_path):
    result = campaigns(16)
    summary, paths = campaign_report.write(tmp_path, result, "python -m baselines.campaign --landings 4096")
    assert [p.name for p in paths] == ["spectrum.json", "per_landing.npz", "spectrum.md", "spectrum.png"]
    data = json.loads((tmp_path / "spectrum.json").read_text())
    for key, kind in {
        "landings": int,
        "controller": str,
        "env": str,
        "seed": int,
        "bottoming_rate": float,
        "exceedance": list,
        "quantiles": dict,
        "distribution": dict,
        "wall_time_s": float,
        "command": str,
        "date": str,
        "cpu": str,
    }.items():
        assert isinstance(data[key], kind), key
    assert (data["landings"], data["controller"], data["env"]) == (LANDINGS, "force_tracking", "gear_env/DropTest-v0")
    per = result["per_landing"]
    assert data["bottoming_rate"] == pytest.approx(per["bottomed"].mean())
    assert set(data["quantiles"]) == set(LEVELS)
    for level in data["quantiles"].values():
        assert level == {"value": None, "low": None, "high": None}  # 4,096 landings: too few for any level
    _check_curve(data["exceedance"], per["peak_ground_force_W"])
    knobs = [c["knob"] for c in data["distribution"]["conditions"]]
    assert knobs == ["sink_rate", "sprung_mass", "lift_ratio"]
    assert data["distribution"]["conditions"][0]["law"]["kind"] == "lognormal"
    saved = np.load(tmp_path / "per_landing.npz")
    _same({k: saved[k] for k in saved.files}, per)
    table = (tmp_path / "spectrum.md").read_text()
    assert table.startswith("Generated by `python -m baselines.campaign --landings 4096` on ")
    assert "n/a (needs ≥ 100,000 landings)" in table and "Bottoming rate:" in table


def test_the_command_line(local_ray, tmp_path, capsys):
    from baselines.campaign.cli import main

    out = tmp_path / "out"
    assert main(["--landings", "64", "--block-size", "64", "--seed", "3", "--out", str(out), "--quiet"]) == 0
    data = json.loads((out / "spectrum.json").read_text())
    assert data["landings"] == 64 and data["seed"] == 3 and data["block_size"] == 64
    assert data["command"].startswith("python -m baselines.campaign --controller force_tracking --landings 64")
    assert "| once per |" in capsys.readouterr().out


@pytest.fixture
def no_ray(monkeypatch):
    """Ray may not start: a bad argument must fail in ``plan``, before any task (or Ray itself) runs."""
    from baselines.campaign import runner

    def refuse(address):
        raise AssertionError("Ray was started")

    monkeypatch.setattr(runner._ray, "session", refuse)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"landings": 0}, "landings"),
        ({"landings": 512, "block_size": 256, "shards": 3}, "shards"),
        ({"seed": -1}, "seed"),
        ({"cpus_per_task": 0}, "cpus_per_task"),
        ({"cpus_per_task": math.nan}, "cpus_per_task"),
        ({"cpus_per_task": math.inf}, "cpus_per_task"),
        ({"controller": None}, "controller"),
        ({"env_kwargs": "abc"}, "env_kwargs"),
        ({"env_kwargs": {"bogus": 1}}, "env_kwargs.*bogus"),
        ({"env_kwargs": {"friction_coefficient_range": (0.05, 0.1)}}, "env_kwargs.*friction_coefficient_range"),
        ({"env": "gear_env/Actuator-v0"}, "no fleet distribution"),
    ],
)
def test_run_validates_its_arguments_before_ray_starts(no_ray, kwargs, field):
    from baselines.campaign import run

    with pytest.raises(ValueError, match=field):
        run(progress=False, **{"landings": 10, **kwargs})


@pytest.mark.parametrize("address", [5, b"ray://host:10001", ["local"]])
def test_an_address_that_is_not_a_string_fails_before_ray_starts(no_ray, address):
    from baselines.campaign.runner import execute, plan

    with pytest.raises(ValueError, match="address must be None or a Ray address"):
        execute(plan(landings=10), address, progress=False)


def test_an_unknown_controller_fails_before_ray_starts(no_ray):
    from baselines.campaign import run

    with pytest.raises(KeyError, match="no_such"):
        run(controller="no_such", landings=10, progress=False)


def test_more_cpus_per_task_than_the_cluster_has_is_refused(local_ray):
    # Ray would keep such a task pending for ever.
    from baselines.campaign import run

    with pytest.raises(ValueError, match="cpus_per_task 4096 is more than the cluster's"):
        run(landings=10, block_size=10, cpus_per_task=4096, progress=False)


def _nodes(*resources):
    """What ``ray.nodes()`` reports for alive nodes of these resources, and a dead node larger than all."""
    dead = {"Alive": False, "Resources": {"CPU": 64.0, "memory": 1e12}}
    return lambda: [{"Alive": True, "Resources": dict(r)} for r in resources] + [dead]


@pytest.mark.parametrize(
    ("nodes", "cpus_per_task", "message"),
    [
        # Two 1-CPU nodes: 2 CPUs in all, but a 2-CPU task fits on neither (Ray kept it pending for ever).
        (
            [{"CPU": 1.0, "memory": 8e9}, {"CPU": 1.0, "memory": 8e9}],
            2,
            r"cpus_per_task 2 is more than the cluster's largest node has \(1 CPUs\)",
        ),
        # The node with the memory has too few CPUs, the node with the CPUs too little memory.
        (
            [{"CPU": 2.0, "memory": 1e6}, {"CPU": 1.0, "memory": 8e9}],
            2,
            "more than the 0.001 GB of Ray memory of the cluster's largest node with at least 2 CPUs",
        ),
    ],
)
def test_a_task_that_fits_on_no_single_node_is_refused(local_ray, monkeypatch, nodes, cpus_per_task, message):
    from baselines.campaign.runner import ClusterTooSmall, execute, plan

    campaign = plan(landings=BLOCK, block_size=BLOCK, cpus_per_task=cpus_per_task, env_kwargs=SHORT)
    monkeypatch.setattr(local_ray, "nodes", _nodes(*nodes))
    with pytest.raises(ClusterTooSmall, match=message):
        execute(campaign, progress=False)


def test_each_task_asks_ray_for_its_blocks_memory_and_the_address_is_the_clusters(local_ray, monkeypatch):
    # Without memory=, a node ran one block per CPU whatever its memory; "local" hid which cluster ran it.
    from baselines.campaign.runner import execute, plan

    asked = []
    remote = local_ray.remote

    def recording(*args, **options):
        asked.append(options)
        return remote(*args, **options)

    monkeypatch.setattr(local_ray, "remote", recording)
    campaign = plan(landings=BLOCK, block_size=BLOCK, env_kwargs=SHORT)
    result = execute(campaign, progress=False)
    assert campaign.block_memory == pytest.approx(60e3 * BLOCK, rel=0.01)  # about 60 kB a landing
    assert [options.get("memory") for options in asked] == [campaign.block_memory]
    assert result["info"]["ray"]["address"] == local_ray.get_runtime_context().gcs_address


def test_a_task_that_fails_for_good_cancels_the_others(local_ray, tmp_path):
    # On a Ray the caller started (it is left running), the other shards ran on after the run had failed.
    from baselines.campaign import run

    blocks = 32
    hook = FailOnce(str(tmp_path), raise_blocks=(0, blocks - 1))  # shard 0 fails at once, shard 1 at its end
    with pytest.raises(Exception, match="injected failure of block 0"):
        run(
            landings=blocks * BLOCK,
            block_size=BLOCK,
            shards=2,
            env_kwargs=SHORT,
            progress=False,
            fail_once=hook,
            max_retries=0,
        )
    # Once a task asking for every CPU has run, shard 1 is over: cancelled, or finished at its failing block.
    everything = local_ray.remote(num_cpus=local_ray.cluster_resources()["CPU"])(lambda: None)
    local_ray.get(everything.remote(), timeout=300)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["block-0"], "shard 1 ran on to its last block"


def test_a_block_larger_than_the_largest_node_is_refused(local_ray):
    # Allocated lazily, such a block's trajectories would get the task killed when touched, then retried.
    from baselines.campaign import run

    with pytest.raises(ValueError, match="a block of 10000000 landings records 600 GB of trajectories"):
        run(landings=10, block_size=10**7, progress=False)


def test_the_command_line_refuses_a_cluster_too_small_as_a_usage_error(local_ray, tmp_path, capsys):
    from baselines.campaign.cli import main

    out = tmp_path / "new" / "campaign"
    argv = ["--landings", "4", "--block-size", "4", "--cpus-per-task", "4096", "--out", str(out), "--quiet"]
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert "cpus_per_task 4096 is more than the cluster's" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # the directories it made for --out are gone again


def test_the_command_line_refuses_bad_arguments_before_simulating(no_ray, tmp_path, capsys):
    from baselines.campaign.cli import main

    blocked = tmp_path / "a_file"
    blocked.write_text("")
    for argv, message in (
        (["--landings", "4", "--out", str(blocked / "sub")], "--out"),
        (["--landings", "-5", "--out", str(tmp_path / "out")], "landings must be a positive integer"),
        (["--controller", "no_such", "--landings", "4", "--out", str(tmp_path / "out")], "no_such"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2
        assert message in capsys.readouterr().err
