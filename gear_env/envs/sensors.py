"""Sensors that are noisy, biased and late (MODEL.md section 8.6): an environment matter, not physics.

A real controller does not see the state.  Each observation channel ``k``, in
its scaled units, is read through

* a **delay** of ``d`` control steps (the same for every channel): the value
  shown at step ``t`` is the true one of step ``t − d`` (the first value held
  until then);
* a **bias** drawn once per episode from ``U(−b_k, b_k)``;
* white **noise** ``N(0, σ_k²)``, fresh every step.

Reward and metrics use the true signals.  Everything random is drawn from the
member's ``np_random`` at reset (the bias, and a 64-bit key), so the same seed
gives the same episode, and a member of a vector environment the same readings
as a single environment seeded alike.  The step's noise is then a pure
function of (key, step, channel): the SplitMix64 sequence (Steele, Lea and
Flood, *Fast splittable pseudorandom number generators*, OOPSLA 2014) at a
counter of (step, channel pair), turned normal by Box–Muller, whose two
independent outputs (cosine and sine) serve the pair's two channels (half the
logarithms and roots of one draw per channel).  That is written here rather than taken
from NumPy because a compiled per-member kernel must draw it for thousands of
members a step; one ``Generator`` call per member per step would cost more than
the physics.
"""

import math
import numbers
from dataclasses import dataclass, replace

import numpy as np

from gear_env._jit import inline_kernel, kernel

_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53


@dataclass(frozen=True)
class SensorModel:
    """Per-channel noise and bias (scaled units of the observation) and a delay in control steps.

    Attributes:
        noise: ``σ_k`` of the white noise, one per observation channel (≥ 0).
        bias: ``b_k``, half-width of the per-episode bias ``U(−b_k, b_k)`` (≥ 0).
        delay: ``d``, whole control steps every reading is late (≥ 0).
    """

    noise: tuple[float, ...]
    bias: tuple[float, ...]
    delay: int = 0

    def __post_init__(self):
        object.__setattr__(self, "noise", _non_negative("noise", self.noise))
        object.__setattr__(self, "bias", _non_negative("bias", self.bias))
        if len(self.noise) != len(self.bias):
            raise ValueError(f"noise and bias need one value per channel, got {len(self.noise)} and {len(self.bias)}")
        if isinstance(self.delay, bool) or not isinstance(self.delay, (int, np.integer)) or self.delay < 0:
            raise ValueError(f"delay must be a non-negative whole number of steps, got {self.delay!r}")
        object.__setattr__(self, "delay", int(self.delay))

    @classmethod
    def ideal(cls, num_channels: int) -> "SensorModel":
        """Perfect sensors: no noise, no bias, no delay."""
        return cls((0.0,) * num_channels, (0.0,) * num_channels, 0)

    @property
    def num_channels(self) -> int:
        return len(self.noise)

    @property
    def is_ideal(self) -> bool:
        return self.delay == 0 and not any(self.noise) and not any(self.bias)

    def draw(self, rng: np.random.Generator) -> tuple[int, tuple[float, ...]]:
        """An episode's noise key and per-channel biases, drawn from ``rng`` (a member's ``np_random``)."""
        key = int(rng.integers(0, 2**64, dtype=np.uint64))
        half_width = np.asarray(self.bias)
        bias = rng.uniform(-half_width, half_width) if half_width.any() else np.zeros(len(self.bias))
        return key, tuple(bias.tolist())

    def scaled(self, noise: float = 1.0, bias: float = 1.0, delay: int | None = None) -> "SensorModel":
        """The same sensors with the noise and the bias scaled (0 switches them off) and, optionally, another delay."""
        for name, factor in (("noise", noise), ("bias", bias)):
            if isinstance(factor, bool) or not isinstance(factor, numbers.Real) or not math.isfinite(factor):
                raise ValueError(f"sensor {name} scale must be a finite number, got {factor!r}")
            if factor < 0:
                raise ValueError(f"sensor {name} scale must be non-negative, got {factor!r}")
        noise, bias = float(noise), float(bias)
        return replace(
            self,
            noise=tuple(noise * s for s in self.noise),
            bias=tuple(bias * b for b in self.bias),
            delay=self.delay if delay is None else delay,
        )


def _non_negative(name, values) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in values)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a sequence of numbers, got {values!r}") from error
    bad = [v for v in out if not (math.isfinite(v) and v >= 0.0)]
    if bad:
        raise ValueError(f"{name} values must be finite and non-negative, got {bad[0]!r} in {values!r}")
    return out


class SensorBank:
    """The per-member sensor state of a batch: keys, biases and the delay line, ``N`` rows."""

    def __init__(self, model: SensorModel, num_members: int):
        self.model = model
        channels = model.num_channels
        self.noise = np.asarray(model.noise, dtype=np.float64)
        self.key = np.zeros(num_members, dtype=np.uint64)
        self.bias = np.zeros((num_members, channels))
        self.history = np.zeros((num_members, model.delay + 1, channels))

    def start(self, i: int, key: int, bias) -> None:
        """Member ``i``'s new episode: its noise key and biases (:meth:`SensorModel.draw`)."""
        self.key[i] = np.uint64(key)
        self.bias[i] = bias


@kernel
def splitmix64(counter):
    """The SplitMix64 output for the state ``counter`` (uint64)."""
    z = counter
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@kernel
def standard_normal_pair(key, counter):
    """Two independent standard normal values, a pure function of ``(key, counter)`` (both uint64).

    Box–Muller on two SplitMix64 draws: ``√(−2·ln u1)·(cos 2πu2, sin 2πu2)``.
    """
    first = splitmix64(key + (np.uint64(2) * counter + np.uint64(1)) * _GAMMA)
    second = splitmix64(key + (np.uint64(2) * counter + np.uint64(2)) * _GAMMA)
    u1 = ((first >> np.uint64(11)) + np.uint64(1)) * _TO_UNIT  # (0, 1]: the logarithm stays finite
    u2 = (second >> np.uint64(11)) * _TO_UNIT
    radius = math.sqrt(-2.0 * math.log(u1))
    angle = 2.0 * math.pi * u2
    return radius * math.cos(angle), radius * math.sin(angle)


@inline_kernel
def read_sensors(values, i, step, key, bias, history, noise):
    """Turn member ``i``'s true readings ``values`` (scaled) into what its sensors show, in place.

    ``step`` counts from the member's reset (0 there: the delay line is filled with the first reading).
    Channels ``2j`` and ``2j + 1`` take the two values of :func:`standard_normal_pair` at the counter
    ``step·⌈channels/2⌉ + j``.
    """
    channels = values.shape[0]
    slots = history.shape[1]
    if step == 0:
        for slot in range(slots):
            for k in range(channels):
                history[i, slot, k] = values[k]
    else:
        for k in range(channels):
            history[i, step % slots, k] = values[k]
    late = (step + 1) % slots  # the oldest slot: written ``slots − 1`` steps ago (or at the reset)
    base = np.uint64(step) * np.uint64((channels + 1) // 2)
    even = odd = 0.0
    for k in range(channels):
        if k % 2 == 0 and (noise[k] > 0.0 or (k + 1 < channels and noise[k + 1] > 0.0)):
            even, odd = standard_normal_pair(key[i], base + np.uint64(k // 2))
        shown = history[i, late, k] + bias[i, k]
        if noise[k] > 0.0:
            shown += noise[k] * (even if k % 2 == 0 else odd)
        values[k] = shown
