"""Parameters of the servo-hydraulic actuator (MODEL.md section 5) and its stand-alone test.

The paper (after Merritt, *Hydraulic Control Systems*) gives the equations but
no values except the 3,000 psi supply, the 25 in starting length and the test
signal; every other default here is **chosen**, as the paper did, "to
accentuate the differences between the two models" (see :class:`ActuatorParams`).
"""

import math
from dataclasses import dataclass, field

from gear_env import units
from gear_env.params import _checks

ACTUATOR_MODELS = ("simple", "compressible", "turbulent")

_SUPPLY_PRESSURE = units.from_psi(3000.0)
_OIL_DENSITY = 850.0
_DISCHARGE_COEFFICIENT = 0.61
_PISTON_AREA = units.from_in2(2.0)
_FLOW_GAIN = units.from_in3(2.0)  # per second: c_x/c_y = 1 in/s, so the paper's test strokes 4 in


def matching_port_area(
    flow_gain, supply_pressure=_SUPPLY_PRESSURE, discharge_coefficient=_DISCHARGE_COEFFICIENT, oil_density=_OIL_DENSITY
):
    """Full-open port area (m²) whose turbulent no-load flow ``C_d·A·√(P_s/ρ)`` equals ``flow_gain`` (m³/s).

    Used for the defaults so that the "turbulent" and the linear valve agree at
    ``P_L = 0``; change it together with ``flow_gain``.
    """
    return flow_gain / (discharge_coefficient * math.sqrt(supply_pressure / oil_density))


@dataclass(frozen=True)
class ActuatorParams:
    """A servo valve and a hydraulic cylinder with its load, in SI units.

    Input: the spool signal ``x ∈ [−1, 1]``; output: the displacement ``y`` (m)
    from ``initial_length``; ``P_L`` the load pressure across the piston (Pa).

    ``model`` selects the equations (MODEL.md section 5):

    * ``"simple"``: incompressible, no leakage, small load: ``ẏ = (c_x/c_y)·x``.
    * ``"compressible"``: the paper's "more complex" model,
      ``q = c_x·x − c_p·P_L``, ``(V/K_B)·Ṗ_L = q − L_leak·P_L − c_y·ẏ``,
      ``M_a·ÿ = c_y·P_L − B·ẏ − K·y − F_load``.
    * ``"turbulent"`` (beyond the paper): the same but with the orifice law
      ``q = C_d·A_port·x·√((P_s − sign(x)·P_L)/ρ)``, made linear in the pressure
      drop below ``transition_pressure`` so that its slope stays finite.

    In every model a relief valve keeps ``|P_L| ≤ P_s``: the pressure rate is
    scaled down linearly over the last ``relief_band`` below ``P_s`` (the relief
    valve cracks) and is zero at ``P_s`` when it pushes outward.

    **Seed** values: ``supply_pressure`` 3,000 psi, ``initial_length`` 25 in.
    **Chosen** values (the paper gives none; like the paper's they are picked to
    show its behaviours on its 8π s test, not to be realistic): ``c_x/c_y`` =
    1 in/s so the half-sine input strokes the simple model exactly 4 in; a
    hydraulic mode of 0.84 rad/s (period 7.5 s, a few oscillations in the run),
    which needs a very soft effective bulk modulus (5e5 Pa, oil full of air in
    soft hoses; real oil is about 1.5e9 Pa) and a heavy load mass (2,000 kg);
    a load spring of a tenth of the hydraulic stiffness, so that the
    compressible model overshoots the simple one; and leakage giving a leak-back
    time constant ``c_y²/((c_p + L_leak)·K)`` of 40 s, so that it drifts back
    toward 25 in over the run.  :data:`gear_env.presets.F15_RETRACTION` uses a
    realistic actuator instead (:func:`gear_env.params.retraction.retraction_actuator`).

    Attributes:
        flow_gain: ``c_x``, valve flow at ``x = 1`` and ``P_L = 0`` (m³/s).
        flow_pressure_coefficient: ``c_p``, drop of valve flow per pascal of load
            pressure (m³/(s·Pa)).
        leakage_coefficient: ``L_leak``, leakage past the piston per pascal (m³/(s·Pa)).
        piston_area: ``c_y`` (m²).
        chamber_volume: ``V`` in ``(V/K_B)·Ṗ_L``, the effective compressed volume
            (m³); for a symmetric double-acting cylinder Merritt's ``V_t/4``.
        bulk_modulus: ``K_B``, effective bulk modulus of the oil and hoses (Pa).
        mass: ``M_a``, the piston plus the load it moves (kg).
        damping: ``B``, viscous damping of piston and load (N·s/m).
        load_stiffness: ``K``, load spring on the piston, free at ``y = 0`` (N/m).
        load_force: ``F_load``, constant external load opposing positive ``y`` (N).
        supply_pressure: ``P_s``, also the relief pressure (Pa).
        relief_band: pressure band below ``P_s`` over which the relief valve
            opens (Pa).
        model: ``"simple"``, ``"compressible"`` or ``"turbulent"``.
        discharge_coefficient: ``C_d`` of the valve ports (turbulent model, -).
        port_area: ``A_port``, port area at ``|x| = 1`` (turbulent model, m²);
            the default gives the same no-load flow as ``flow_gain``.
        oil_density: ``ρ`` (turbulent model, kg/m³).
        transition_pressure: pressure drop below which the turbulent law turns
            linear (Pa).
        initial_length: actuator length at ``y = 0`` (m); the retraction takes
            its length from the linkage instead.
    """

    flow_gain: float = _FLOW_GAIN
    flow_pressure_coefficient: float = 2.0e-10
    leakage_coefficient: float = 1.2e-10
    piston_area: float = _PISTON_AREA
    chamber_volume: float = 6.5e-4
    bulk_modulus: float = 5.0e5
    mass: float = 2000.0
    damping: float = 50.0
    load_stiffness: float = 130.0
    load_force: float = 0.0
    supply_pressure: float = _SUPPLY_PRESSURE
    relief_band: float = 0.02 * _SUPPLY_PRESSURE
    model: str = "compressible"
    discharge_coefficient: float = _DISCHARGE_COEFFICIENT
    port_area: float = matching_port_area(_FLOW_GAIN)
    oil_density: float = _OIL_DENSITY
    transition_pressure: float = 0.01 * _SUPPLY_PRESSURE
    initial_length: float = units.from_in(25.0)

    def __post_init__(self):
        for name in (
            "flow_gain",
            "piston_area",
            "chamber_volume",
            "bulk_modulus",
            "mass",
            "supply_pressure",
            "relief_band",
            "port_area",
            "oil_density",
            "transition_pressure",
            "initial_length",
        ):
            _checks.positive(f"ActuatorParams.{name}", getattr(self, name))
        for name in ("flow_pressure_coefficient", "leakage_coefficient", "damping", "load_stiffness"):
            _checks.non_negative(f"ActuatorParams.{name}", getattr(self, name))
        _checks.finite("ActuatorParams.load_force", self.load_force)
        _checks.within("ActuatorParams.discharge_coefficient", self.discharge_coefficient, 1e-3, 1.0)
        _checks.one_of("ActuatorParams.model", self.model, ACTUATOR_MODELS)
        # Above the supply the turbulent law would be linear at every pressure the relief valve allows.
        if self.transition_pressure >= self.supply_pressure:
            raise ValueError(
                f"ActuatorParams.transition_pressure must be below supply_pressure ({self.supply_pressure!r} Pa), "
                f"got {self.transition_pressure!r}"
            )
        if self.relief_band >= self.supply_pressure:
            raise ValueError(
                f"ActuatorParams.relief_band must be below supply_pressure ({self.supply_pressure!r} Pa), "
                f"got {self.relief_band!r}"
            )

    @property
    def velocity_gain(self) -> float:
        """``c_x/c_y`` (m/s): the simple model's speed at ``x = 1``."""
        return self.flow_gain / self.piston_area

    @property
    def hydraulic_stiffness(self) -> float:
        """``K_B·c_y²/V`` (N/m), the oil column's spring on the piston."""
        return self.bulk_modulus * self.piston_area**2 / self.chamber_volume

    @property
    def natural_frequency(self) -> float:
        """``√((K_B·c_y²/V + K)/M_a)`` (rad/s), the piston on the oil column and the load spring."""
        return math.sqrt((self.hydraulic_stiffness + self.load_stiffness) / self.mass)

    @property
    def stall_force(self) -> float:
        """``c_y·P_s`` (N), the largest force the relief valve lets the piston make."""
        return self.piston_area * self.supply_pressure


@dataclass(frozen=True)
class ActuatorTestConfig:
    """The paper's stand-alone actuator test (MODEL.md section 5).

    At rest at ``actuator.initial_length`` (25 in), input ``x(t) = sin(t/2)`` for
    ``0 ≤ t ≤ 2π`` and zero after, run ``duration`` (8π s).

    Attributes:
        actuator: the actuator and its load.
        duration: simulated time (s); the paper ran 8π s.
        time_step: sampling step (s), the paper's RK4 step 0.027 s; the input is
            held over each step (at its average over the step) and the
            trajectory is recorded at this step.
        max_substep: the largest RK4 step (s), for accuracy; the integrator takes
            more where the hydraulics are stiff.
    """

    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    duration: float = 8.0 * math.pi
    time_step: float = 0.027
    max_substep: float = 0.009

    def __post_init__(self):
        if not isinstance(self.actuator, ActuatorParams):
            raise ValueError(f"ActuatorTestConfig.actuator must be an ActuatorParams, got {self.actuator!r}")
        _checks.positive("ActuatorTestConfig.duration", self.duration)
        _checks.positive("ActuatorTestConfig.time_step", self.time_step)
        _checks.positive("ActuatorTestConfig.max_substep", self.max_substep)
        if self.time_step > self.duration:
            raise ValueError(
                f"ActuatorTestConfig.time_step must not exceed duration ({self.duration!r} s), got {self.time_step!r}"
            )

    @property
    def num_steps(self) -> int:
        """Steps of the run: ``time_step`` rounded up into a whole number of steps over ``duration``."""
        return int(math.ceil(self.duration / self.time_step - 1e-9))

    @property
    def step(self) -> float:
        """The step taken (s), ``duration / num_steps``: at most ``time_step`` (0.026995 s for the paper's run)."""
        return self.duration / self.num_steps
