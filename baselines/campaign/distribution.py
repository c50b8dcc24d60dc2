"""The touchdown conditions of a fleet's landings: :class:`FleetDistribution` and :data:`DISTRIBUTIONS`.

A distribution is a tuple of :class:`Condition`: one environment knob (a key of the environment's
``reset(options=...)``: ``sink_rate``, ``sprung_mass``, ``lift_ratio``, ...) and the marginal law of its
value, independent of the others.  Values are in the units of the environment's randomization keyword
for that knob (``sink_rate_range`` in m/s, ``sprung_mass_scale_range`` a factor on the nominal sprung
mass, ``lift_ratio_range`` a fraction of the weight), so that the distribution's support is a valid
range box for the environment and a drawn value becomes the pinned SI option as the environment itself
turns a drawn range value into one (``value × knob_unit``).

Every law is drawn by inverting its CDF at uniforms: landing ``j`` of block ``b`` (``j = b·B + i``)
gets the ``i``-th uniform of each condition from ``numpy.random.default_rng([seed, b])``, drawn for
the whole block of ``B`` landings in condition order (:meth:`FleetDistribution.draw`), so a landing's
conditions depend on ``(seed, j, B)`` only: not on how many landings the campaign has, nor on how it
is sharded.

A later version of an environment extends its fleet by appending conditions for its new knobs
(:data:`FLEET_V1` is ``FLEET_V0.conditions + (...)``) and an entry in :data:`DISTRIBUTIONS` under its id.
Appending conditions leaves the earlier conditions' draws unchanged (each condition has its own row of
uniforms): a v1 landing has the sink rate, mass and lift of the v0 landing of the same index.

The distribution of ``gear_env/DropTest-v0``, :data:`FLEET_V0`, is that of transport-aircraft
landings applied to the package's F-15-like gear (the published statistics are of transport aircraft;
the campaign asks what this gear and controller would see in such a fleet's landings):

* sink rate: log-normal, median 1.6 ft/s, log-standard deviation 0.35, truncated to [0, 12] ft/s.
  **Chosen** to match NACA Report 1214 (N. S. Silsby, *Statistical measurements of contact conditions
  of 478 transport-airplane landings during routine daytime operations*, 1955; also NACA TN 3194): in
  1,000 landings the sinking speed equalled or exceeded once is 3.5 ft/s in calm air and 4.7 ft/s in
  gusty air; this law gives 4.7 ft/s once per 1,000 landings (gusty), a mean of 1.70 ft/s, 5.9 ft/s once
  per 10⁴, 7.1 ft/s once per 10⁵ and 8.4 ft/s once per 10⁶.  The log-normal form is chosen (a positive,
  right-skewed law); the FAA's later surveys, the video landing parameter surveys (e.g. DOT/FAA/AR-97/106,
  Washington National Airport, 1999) and the statistical loads reports of the University of Dayton
  Research Institute (DOT/FAA/AR-98/28 B737-400, AR-02/35 A320, AR-03/44 CRJ100, AR-04/44 B747-400),
  publish touchdown sink-speed distributions of the same kind; their figures are not transcribed here.
  The 12 ft/s top is FAR 25.723's reserve-energy sink rate (beyond it the gear is not designed; the law
  puts about 4·10⁻⁹ of its mass above it).
* sprung mass (landing weight): normal, mean 0.9, standard deviation 0.05 of the preset's sprung mass,
  truncated to [0.75, 1.0].  The mean is NACA Report 1214's assumed loading (0.9 of the maximum
  permissible landing weight, the preset's sprung mass taken as the gear's share of it); the spread and
  the bounds are **chosen**.
* lift at touchdown: normal, mean 0.95, standard deviation 0.05 of the weight, truncated to [0.8, 1.0].
  **Chosen**: at touchdown the wing still carries about the weight (FAR 25.473 takes lift equal to the
  weight for the limit drop and allows no more).

Seal friction and gas preload keep the preset's values in both fleets (no condition draws them): their
spread is a matter of manufacturing and servicing tolerance the landing statistics do not cover.

The distribution of ``gear_env/DropTest-v1``, :data:`FLEET_V1`, is :data:`FLEET_V0` and the in-service
knobs (MODEL.md 8.3-8.5), each independent of the others:

* ambient temperature (the day at the airfield, and the gas's at touchdown): normal, mean 288.15 K
  (15 °C, the ISA sea-level day), standard deviation 12 K, truncated to [233.15, 323.15] K
  (−40 °C to +50 °C).  **Chosen**: the mean is the standard day the preset is charged at, the spread a
  chosen figure for a fleet that flies from temperate and hot or cold fields alike, the bounds the
  benchmark's in-service range (``baselines.benchmark.drop_test.IN_SERVICE_RANGES``).  The law puts
  about 2·10⁻⁶ of its mass below −40 °C and 1.8·10⁻³ above +50 °C before truncation.
* touchdown (horizontal) speed: normal, mean 60 m/s, standard deviation 4 m/s, truncated to [50, 75] m/s.
  **Chosen** around the in-service preset's 60 m/s (about an F-15's touchdown speed); NACA Report 1214
  and the FAA's video landing parameter surveys (DOT/FAA/AR-97/106) measure horizontal or ground speeds
  at contact, of transport aircraft, whose figures are not transcribed here.
* oil deficit: uniform on [0, 0.05] of ``strut.extended_volume`` (0 to 5 % of the gas volume's oil
  missing).  **Chosen**: the benchmark's in-service range, uniform for want of servicing records.
* valve time constant: uniform on [1.5, 4] ms.  **Chosen**: the benchmark's in-service range (the preset's
  2 ms valve, from a fresh to a worn one).

The sensors are the v1 environment's default (noisy, biased and one step late); their noise key and
biases are drawn per landing (:class:`baselines.campaign.runner.PinnedConditions`), not by a condition.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from gear_env import units
from gear_env.params._checks import count
from gear_env.params.strut import STANDARD_TEMPERATURE

__all__ = [
    "DISTRIBUTIONS",
    "FLEET_V0",
    "FLEET_V1",
    "Condition",
    "FleetDistribution",
    "LogNormal",
    "TruncatedNormal",
    "Uniform",
    "distribution_for",
]


def _finite(owner: str, name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{owner}.{name} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{owner}.{name} must be finite, got {value!r}")
    return value


def _bounds(owner: str, low, high) -> None:
    if not low < high:
        raise ValueError(f"{owner}.low must be below {owner}.high, got low={low!r}, high={high!r}")


def _ndtr(x):
    from scipy.special import ndtr

    return ndtr(x)


def _ndtri(p):
    from scipy.special import ndtri

    return ndtri(p)


def _truncated_standard_normal(za: float, zb: float, u: np.ndarray, law: str) -> np.ndarray:
    """Quantiles at ``u`` of the standard normal truncated to ``[za, zb]``.

    A window above the mean goes through the survival function: there ``Φ`` rounds towards 1 and the window's
    quantiles collapsed onto its top (9 to 10 standard deviations up gave 10 everywhere), where ``Φ(−z)``
    keeps its digits.  A window with no probability in double precision is a ``ValueError`` naming ``law``.
    """
    above = za > 0.0
    # The window's ends as probabilities: Φ(−z) from the top of the window above the mean, else Φ(z).
    lower, upper = (_ndtr(-zb), _ndtr(-za)) if above else (_ndtr(za), _ndtr(zb))
    if not upper > lower:
        raise ValueError(f"{law}: the truncation window has no probability in double precision")
    if above:
        return -_ndtri(upper - u * (upper - lower))
    return _ndtri(lower + u * (upper - lower))


@dataclass(frozen=True)
class Uniform:
    """Uniform on ``[low, high]``.

    Attributes:
        low, high: the bounds (finite, ``low < high``).
    """

    low: float
    high: float

    kind = "uniform"

    def __post_init__(self):
        _finite("Uniform", "low", self.low)
        _finite("Uniform", "high", self.high)
        _bounds("Uniform", self.low, self.high)

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """The quantile function at uniforms ``u`` in ``[0, 1)``."""
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class TruncatedNormal:
    """Normal of ``mean`` and ``sd`` truncated to ``[low, high]`` (renormalized, not clipped).

    Attributes:
        mean, sd: the parameters of the untruncated normal (``sd > 0``).
        low, high: the truncation bounds (finite, ``low < high``).
    """

    mean: float
    sd: float
    low: float
    high: float

    kind = "truncated_normal"

    def __post_init__(self):
        for name in ("mean", "sd", "low", "high"):
            _finite("TruncatedNormal", name, getattr(self, name))
        if self.sd <= 0.0:
            raise ValueError(f"TruncatedNormal.sd must be positive, got {self.sd!r}")
        _bounds("TruncatedNormal", self.low, self.high)

    def ppf(self, u: np.ndarray) -> np.ndarray:
        za, zb = (self.low - self.mean) / self.sd, (self.high - self.mean) / self.sd
        return np.clip(self.mean + self.sd * _truncated_standard_normal(za, zb, u, repr(self)), self.low, self.high)


@dataclass(frozen=True)
class LogNormal:
    """Log-normal of ``median`` and log-standard deviation ``sigma``, truncated to ``[low, high]``.

    Attributes:
        median: ``exp(μ)`` (positive).
        sigma: the standard deviation of the logarithm (positive).
        low, high: the truncation bounds (``0 ≤ low < high``, ``high`` finite: the environment's range
            box needs a top).
    """

    median: float
    sigma: float
    low: float
    high: float

    kind = "lognormal"

    def __post_init__(self):
        for name in ("median", "sigma", "low", "high"):
            _finite("LogNormal", name, getattr(self, name))
        if self.median <= 0.0:
            raise ValueError(f"LogNormal.median must be positive, got {self.median!r}")
        if self.sigma <= 0.0:
            raise ValueError(f"LogNormal.sigma must be positive, got {self.sigma!r}")
        if self.low < 0.0:
            raise ValueError(f"LogNormal.low must be non-negative, got {self.low!r}")
        _bounds("LogNormal", self.low, self.high)

    def _z(self, x: float) -> float:
        return -math.inf if x == 0.0 else math.log(x / self.median) / self.sigma

    def ppf(self, u: np.ndarray) -> np.ndarray:
        z = _truncated_standard_normal(self._z(self.low), self._z(self.high), u, repr(self))
        return np.clip(self.median * np.exp(self.sigma * z), self.low, self.high)

    def exceeded_once_in(self, landings: float) -> float:
        """The value exceeded with probability ``1/landings`` (truncation ignored: for the docs' figures)."""
        return self.median * math.exp(self.sigma * float(_ndtri(1.0 - 1.0 / landings)))


MARGINALS = (Uniform, TruncatedNormal, LogNormal)


@dataclass(frozen=True)
class Condition:
    """One touchdown condition: an environment knob and the law of its value.

    Attributes:
        knob: the knob's name in the environment's ``reset(options=...)`` (``"sink_rate"``).
        law: a :class:`LogNormal`, :class:`TruncatedNormal` or :class:`Uniform`, in the units of the
            environment's range keyword for the knob (SI, or a factor for a ``*_scale_range``).
        units: those units, for the report (``"m/s"``, ``"× nominal"``).
        source: where the law comes from, or why it was chosen.
    """

    knob: str
    law: object
    units: str = ""
    source: str = ""

    def __post_init__(self):
        if not isinstance(self.knob, str) or not self.knob.isidentifier():
            raise ValueError(f"Condition.knob must be an option name, got {self.knob!r}")
        if not isinstance(self.law, MARGINALS):
            kinds = ", ".join(m.__name__ for m in MARGINALS)
            raise ValueError(f"Condition.law must be one of {kinds}, got {self.law!r}")
        for name in ("units", "source"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"Condition.{name} must be a string, got {getattr(self, name)!r}")

    @property
    def support(self) -> tuple[float, float]:
        """``(low, high)`` of the law."""
        return (float(self.law.low), float(self.law.high))

    def describe(self) -> dict:
        """The condition as JSON-ready data."""
        law = {"kind": self.law.kind, **asdict(self.law)}
        return {"knob": self.knob, "units": self.units, "law": law, "source": self.source}


@dataclass(frozen=True)
class FleetDistribution:
    """Independent touchdown conditions of a fleet's landings, drawn per landing (see the module).

    Attributes:
        name: a short name for the report.
        conditions: the :class:`Condition` of each knob (distinct knobs, at least one).
    """

    name: str
    conditions: tuple

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"FleetDistribution.name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.conditions, tuple) or not self.conditions:
            raise ValueError(f"FleetDistribution.conditions must be a non-empty tuple, got {self.conditions!r}")
        for condition in self.conditions:
            if not isinstance(condition, Condition):
                raise ValueError(f"FleetDistribution.conditions must hold Condition objects, got {condition!r}")
        knobs = [c.knob for c in self.conditions]
        repeated = sorted({k for k in knobs if knobs.count(k) > 1})
        if repeated:
            raise ValueError(f"FleetDistribution.conditions repeat the knob(s) {repeated}")

    @property
    def knobs(self) -> tuple[str, ...]:
        return tuple(c.knob for c in self.conditions)

    def draw(self, seed: int, block: int, size: int) -> dict:
        """The conditions of block ``block``'s ``size`` landings: ``{knob: (size,) float64}``, in landing order.

        One generator per block, ``numpy.random.default_rng([seed, block])``; its ``(len(conditions), size)``
        uniforms are drawn at once, condition ``k``'s landings from row ``k``.
        """
        for name, value, least in (("seed", seed, 0), ("block", block, 0), ("size", size, 1)):
            count(name, value, least)
        uniforms = np.random.default_rng([int(seed), int(block)]).random((len(self.conditions), int(size)))
        return {c.knob: np.asarray(c.law.ppf(uniforms[k]), dtype=np.float64) for k, c in enumerate(self.conditions)}

    def describe(self) -> dict:
        """The distribution as JSON-ready data (the ``distribution`` entry of ``spectrum.json``)."""
        return {"name": self.name, "conditions": [c.describe() for c in self.conditions]}


_NACA_1214 = (
    "NACA Report 1214 (Silsby 1955, 478 transport landings at Washington National): 3.5 ft/s (calm) and "
    "4.7 ft/s (gusty) equalled or exceeded once per 1,000 landings"
)

#: The fleet of ``gear_env/DropTest-v0`` (see the module for the sources and what is chosen).
FLEET_V0 = FleetDistribution(
    "transport fleet (NACA 1214; chosen spreads)",
    (
        Condition(
            "sink_rate",
            LogNormal(units.from_ft_per_s(1.6), 0.35, 0.0, units.from_ft_per_s(12.0)),
            "m/s",
            f"log-normal chosen to match {_NACA_1214} (4.7 ft/s); truncated at FAR 25.723's 12 ft/s",
        ),
        Condition(
            "sprung_mass",
            TruncatedNormal(0.9, 0.05, 0.75, 1.0),
            "× nominal",
            "mean 0.9 of the maximum landing weight (NACA Report 1214's assumed loading); spread and bounds chosen",
        ),
        Condition(
            "lift_ratio",
            TruncatedNormal(0.95, 0.05, 0.8, 1.0),
            "× weight",
            "chosen: about the weight at touchdown, at most the weight (FAR 25.473)",
        ),
    ),
)

#: The fleet of ``gear_env/DropTest-v1``: :data:`FLEET_V0` and the in-service knobs (see the module).
FLEET_V1 = FleetDistribution(
    "transport fleet (NACA 1214; chosen spreads), in service",
    FLEET_V0.conditions
    + (
        Condition(
            "ambient_temperature",
            TruncatedNormal(STANDARD_TEMPERATURE, 12.0, 233.15, 323.15),
            "K",
            "chosen: the ISA day (15 °C) with a 12 K spread, truncated to -40..+50 °C (the benchmark's range)",
        ),
        Condition(
            "horizontal_speed",
            TruncatedNormal(60.0, 4.0, 50.0, 75.0),
            "m/s",
            "chosen around the in-service preset's 60 m/s (an F-15's touchdown speed)",
        ),
        Condition(
            "oil_deficit",
            Uniform(0.0, 0.05),
            "× extended gas volume",
            "chosen: 0-5 % of the gas volume's oil missing (the benchmark's in-service range)",
        ),
        Condition(
            "valve_time_constant",
            Uniform(0.0015, 0.004),
            "s",
            "chosen: a 1.5-4 ms valve lag (the benchmark's in-service range)",
        ),
    ),
)

#: The fleet distribution of each environment, by registered id.
DISTRIBUTIONS: dict[str, FleetDistribution] = {"gear_env/DropTest-v0": FLEET_V0, "gear_env/DropTest-v1": FLEET_V1}


def distribution_for(env_id: str) -> FleetDistribution:
    """The :data:`DISTRIBUTIONS` entry of ``env_id``; ``ValueError`` naming the known ids otherwise."""
    if env_id not in DISTRIBUTIONS:
        raise ValueError(f"no fleet distribution for {env_id!r}; known: {', '.join(DISTRIBUTIONS)}")
    return DISTRIBUTIONS[env_id]
