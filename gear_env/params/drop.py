"""Parameters of the two-mass drop test (MODEL.md sections 3 and 8) and its configuration."""

import math
from dataclasses import dataclass, field, fields

from gear_env import units
from gear_env.params import _checks
from gear_env.params.strut import STANDARD_TEMPERATURE, StrutParams, TireParams

#: The in-service fields of MODEL.md section 8, per group of :class:`DropTestConfig`.  At their defaults the
#: drop test is the laboratory drop of sections 1–3 (v0), bit for bit.
IN_SERVICE_FIELDS = {
    "strut": (
        "rebound_orifice_area",
        "thermal_time_constant",
        "heat_capacity_ratio",
        "service_temperature",
        "oil_deficit",
        "valve_rate_limit",
        "fore_aft_frequency",
        "fore_aft_damping_ratio",
        "bearing_friction",
        "axle_to_bearing",
        "bearing_separation",
    ),
    "tire": ("rolling_radius", "wheel_inertia", "peak_friction", "slip_scale"),
    "drop": ("horizontal_speed", "ambient_temperature"),
}


def _defaults(kind) -> dict:
    return {f.name: f.default for f in fields(kind)}


@dataclass(frozen=True)
class DropParams:
    """The dropped masses and the drop condition, in SI units.

    Defaults: the paper's 10,000 lbf static load as the sprung mass, a
    **chosen** 200 lb unsprung mass (wheel, axle, piston), no lift (the paper's
    case: the ground force settles at the weight), the FAR 25.473 limit sink
    rate of 10 ft/s, starting at touchdown (``drop_height`` 0, **chosen**).
    In service (MODEL.md 8.3, 8.5) the aircraft also moves forward and the day
    has its own temperature; the defaults (no forward speed, 15 °C) are the
    laboratory drop.

    Attributes:
        sprung_mass: ``M`` (kg).
        unsprung_mass: ``m`` (kg).
        lift_ratio: ``λ``, the wing lift as a fraction of the weight ``(M + m)·g``,
            constant during the drop; FAR 25 allows up to 1.
        sink_rate: ``v0``, the downward speed of both masses at the start (m/s).
        drop_height: ``h``, the tire's height above the ground at the start (m).
        horizontal_speed: ``V_x``, the aircraft's forward speed, held during the drop (m/s,
            MODEL.md 8.5); the wheel touches down not rotating and must spin up.  0 (default):
            no drag, as v0.  In service 60 m/s (chosen).
        ambient_temperature: ``T_a``, the temperature of the day and of the gas at the start (K,
            MODEL.md 8.3): ``P_0 = P_ext·T_a/T_s``.  Default 288.15 K (= the service temperature,
            v0); in service randomized from −40 °C to +50 °C (chosen).
    """

    sprung_mass: float = units.from_lbf(10_000.0) / units.STANDARD_GRAVITY
    unsprung_mass: float = units.from_lb(200.0)
    lift_ratio: float = 0.0
    sink_rate: float = units.from_ft_per_s(10.0)
    drop_height: float = 0.0
    horizontal_speed: float = 0.0
    ambient_temperature: float = STANDARD_TEMPERATURE

    def __post_init__(self):
        _checks.positive("DropParams.sprung_mass", self.sprung_mass)
        _checks.positive("DropParams.unsprung_mass", self.unsprung_mass)
        _checks.within("DropParams.lift_ratio", self.lift_ratio, 0.0, 1.0)
        _checks.non_negative("DropParams.sink_rate", self.sink_rate)
        _checks.non_negative("DropParams.drop_height", self.drop_height)
        _checks.non_negative("DropParams.horizontal_speed", self.horizontal_speed)
        _checks.positive("DropParams.ambient_temperature", self.ambient_temperature)

    @property
    def total_mass(self) -> float:
        """``M + m`` (kg)."""
        return self.sprung_mass + self.unsprung_mass

    @property
    def weight(self) -> float:
        """``W = (M + m)·g`` (N), the unit of the drop-test loads."""
        return self.total_mass * units.STANDARD_GRAVITY

    @property
    def touchdown_speed(self) -> float:
        """``v_td = √(v0² + 2·(1 − λ)·g·h)`` (m/s): the speed the simulated fall reaches the ground at.

        MODEL.md section 3 writes ``√(v0² + 2·g·h)`` but holds the lift constant for the whole test, the fall
        included, as the simulation does, so a fall from ``h`` with lift accelerates at ``(1 − λ)·g``: the
        formula without ``(1 − λ)`` put a raised drop's energy, and the bounds computed from it, above what
        lands (at λ = 0.5 and 18.65 in, 10 ft/s against the 7.07 landed). The same value at λ = 0 or h = 0.
        """
        fall = 2.0 * (1.0 - self.lift_ratio) * units.STANDARD_GRAVITY * self.drop_height
        return math.sqrt(self.sink_rate**2 + fall)


@dataclass(frozen=True)
class DropTestConfig:
    """Everything that defines one drop-test simulation.

    Change a field with :func:`dataclasses.replace`, for example
    ``replace(config, drop=replace(config.drop, sink_rate=3.6))``.

    Attributes:
        strut: the oleo-pneumatic strut.
        tire: the tire.
        drop: masses, lift and sink rate.
        duration: simulated time of a full drop (s); the paper ran 1.8 s.
        time_step: the sampling and control period (s): the orifice command is
            held over one step, and trajectories are recorded at this step.
        max_substep: the largest integration step (s).  The integrator takes at
            least ``ceil(time_step / max_substep)`` RK4 sub-steps per time step
            and more where the orifice damping makes the system stiff; the
            paper's 0.0006 s RK4 step is a comparison point, not a limit.
    """

    strut: StrutParams = field(default_factory=StrutParams)
    tire: TireParams = field(default_factory=TireParams)
    drop: DropParams = field(default_factory=DropParams)
    duration: float = 1.5
    time_step: float = 1.0e-3
    max_substep: float = 5.0e-4

    def __post_init__(self):
        for name, kind in (("strut", StrutParams), ("tire", TireParams), ("drop", DropParams)):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"DropTestConfig.{name} must be a {kind.__name__}, got {getattr(self, name)!r}")
        _checks.positive("DropTestConfig.duration", self.duration)
        _checks.positive("DropTestConfig.time_step", self.time_step)
        _checks.positive("DropTestConfig.max_substep", self.max_substep)
        if self.time_step > self.duration:
            raise ValueError(
                f"DropTestConfig.time_step must not exceed duration ({self.duration!r} s), got {self.time_step!r}"
            )
        static_load = self.drop.sprung_mass * units.STANDARD_GRAVITY
        preload = self.strut.charged_preload(self.drop.ambient_temperature)
        if preload >= static_load:
            raise ValueError(
                f"StrutParams preload (extended_pressure·piston_area, at the ambient temperature "
                f"{self.drop.ambient_temperature!r} K) must be below the static load "
                f"sprung_mass·g = {static_load!r} N, got {preload!r} N"
            )

    @property
    def in_service(self) -> bool:
        """Whether any in-service field (:data:`IN_SERVICE_FIELDS`, MODEL.md section 8) is off its default.

        ``simulate.drop_test`` then adds the in-service series and metrics; a v0 config gives
        exactly what it gave before section 8.
        """
        for group, names in IN_SERVICE_FIELDS.items():
            params = getattr(self, group)
            defaults = _defaults(type(params))
            if any(getattr(params, name) != defaults[name] for name in names):
                return True
        return False
