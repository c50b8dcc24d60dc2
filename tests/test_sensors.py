"""The sensor model of MODEL.md section 8.6: delay, per-episode bias and white noise, drawn reproducibly."""

import numpy as np
import pytest

from gear_env.envs.sensors import SensorBank, SensorModel, read_sensors, splitmix64, standard_normal_pair


def test_splitmix64_matches_the_published_sequence():
    # SplitMix64 seeded with 0: state advances by the golden gamma, outputs as in the reference implementation.
    gamma = 0x9E3779B97F4A7C15
    first = [int(splitmix64(np.uint64((k * gamma) % 2**64))) for k in (1, 2, 3)]
    assert first == [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F]


def test_noise_is_standard_normal_and_white():
    key = np.uint64(123456789)
    pairs = np.array([standard_normal_pair(key, np.uint64(c)) for c in range(100_000)])
    z = pairs.reshape(-1)  # the order the channels take them in
    assert abs(z.mean()) < 4.0 / np.sqrt(z.size)
    assert z.std() == pytest.approx(1.0, rel=0.01)
    assert np.mean(np.abs(z) > 1.96) == pytest.approx(0.05, abs=0.003)
    assert abs(np.corrcoef(z[:-1], z[1:])[0, 1]) < 0.01
    # The pair's two values are independent: uncorrelated, and so are their squares (not so for a shared draw).
    assert abs(np.corrcoef(pairs[:, 0], pairs[:, 1])[0, 1]) < 0.01
    assert abs(np.corrcoef(pairs[:, 0] ** 2, pairs[:, 1] ** 2)[0, 1]) < 0.02
    other = np.array([standard_normal_pair(np.uint64(987654321), np.uint64(c)) for c in range(10_000)]).reshape(-1)
    assert abs(np.corrcoef(z[:20_000], other)[0, 1]) < 0.03


def _readings(model, seed, true_values):
    bank = SensorBank(model, 1)
    bank.start(0, *model.draw(np.random.default_rng(seed)))
    out = []
    for step, value in enumerate(true_values):
        values = np.array(value, dtype=np.float64)
        read_sensors(values, 0, step, bank.key, bank.bias, bank.history, bank.noise)
        out.append(values)
    return np.array(out), bank


def test_delay_shows_the_reading_of_d_steps_before():
    truth = [[float(t), -float(t)] for t in range(10)]
    shown, _ = _readings(SensorModel((0.0, 0.0), (0.0, 0.0), delay=3), 0, truth)
    np.testing.assert_array_equal(shown[3:], np.array(truth[:-3]))
    np.testing.assert_array_equal(shown[:3], [truth[0]] * 3)  # the first reading is held until then
    undelayed, _ = _readings(SensorModel((0.0, 0.0), (0.0, 0.0), delay=0), 0, truth)
    np.testing.assert_array_equal(undelayed, truth)


def test_bias_is_drawn_once_per_episode_within_its_width():
    model = SensorModel((0.0, 0.0), (0.01, 0.0), delay=0)
    biases = []
    for seed in range(400):
        shown, bank = _readings(model, seed, [[1.0, 1.0]] * 5)
        assert np.all(shown[:, 0] == shown[0, 0]) and np.all(shown[:, 1] == 1.0)
        biases.append(bank.bias[0, 0])
    biases = np.array(biases)
    assert np.all(np.abs(biases) <= 0.01)
    assert biases.std() == pytest.approx(0.01 / np.sqrt(3.0), rel=0.1)  # U(-b, b)


def test_noise_has_its_sigma_per_channel_and_the_same_seed_gives_the_same_episode():
    model = SensorModel((0.02, 0.0), (0.0, 0.0), delay=1)
    shown, _ = _readings(model, 7, [[0.5, 0.5]] * 4000)
    assert (shown[:, 0] - 0.5).std() == pytest.approx(0.02, rel=0.05)
    assert np.all(shown[:, 1] == 0.5)
    again, _ = _readings(model, 7, [[0.5, 0.5]] * 4000)
    np.testing.assert_array_equal(again, shown)
    other, _ = _readings(model, 8, [[0.5, 0.5]] * 4000)
    assert not np.array_equal(other, shown)


def test_channels_sharing_a_pair_are_independent_with_their_own_sigma():
    model = SensorModel((0.02, 0.05, 0.01), (0.0, 0.0, 0.0), delay=0)
    shown, _ = _readings(model, 3, [[0.0, 0.0, 0.0]] * 20_000)
    np.testing.assert_allclose(shown.std(axis=0), [0.02, 0.05, 0.01], rtol=0.03)
    correlation = np.corrcoef(shown.T)
    assert np.all(np.abs(correlation[np.triu_indices(3, 1)]) < 0.03)


def test_scaled_and_ideal_models():
    model = SensorModel((0.01, 0.02), (0.005, 0.0), delay=1)
    assert model.scaled(noise=0.0, bias=0.0, delay=0).is_ideal
    assert model.scaled(noise=2.0).noise == (0.02, 0.04)
    assert SensorModel.ideal(3).is_ideal and SensorModel.ideal(3).num_channels == 3
    assert not model.is_ideal


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"noise": (0.1, -0.1), "bias": (0.0, 0.0)}, "noise"),
        ({"noise": (0.1, float("nan")), "bias": (0.0, 0.0)}, "noise"),
        ({"noise": (0.1,), "bias": (0.0, float("inf"))}, "bias"),
        ({"noise": (0.1,), "bias": (0.0, 0.0)}, "one value per channel"),
        ({"noise": (0.1,), "bias": (0.0,), "delay": -1}, "delay"),
        ({"noise": (0.1,), "bias": (0.0,), "delay": 1.5}, "delay"),
    ],
)
def test_bad_sensor_models_raise_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SensorModel(**kwargs)


def test_bad_scales_raise():
    model = SensorModel((0.1,), (0.1,))
    with pytest.raises(ValueError, match="noise"):
        model.scaled(noise=-1.0)
    with pytest.raises(ValueError, match="bias"):
        model.scaled(bias=float("nan"))
