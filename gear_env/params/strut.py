"""Parameters of the oleo-pneumatic strut and the tire (MODEL.md sections 1 and 2)."""

from dataclasses import dataclass

from gear_env import units
from gear_env.params import _checks

# The paper's sizing (MODEL.md section 1): 10,000 lbf static load at 1500 psi,
# 5,000 lbf preload, 20.8 in of gas column above the piston.
_PISTON_AREA = units.from_lbf(10_000.0) / units.from_psi(1500.0)

FRICTION_MODELS = ("single", "dual")


@dataclass(frozen=True)
class StrutParams:
    """An oleo-pneumatic strut, in SI units.

    The defaults are the paper's F-15-like nose-gear strut (MODEL.md section 1):
    1500 psi static pressure under a 10,000 lbf static load gives the piston
    area; the 5,000 lbf preload gives the extended pressure; 20.8 in of gas
    column above the piston gives the extended volume.  **Chosen** values (the
    paper gives none): ``oil_density`` (hydraulic oil; the paper's "twice
    water" contradicts its own "between water and glycerin"), ``orifice_area``
    (about the best fixed orifice for a 10 ft/s drop without lift),
    ``max_stroke``, the end-stop stiffness and damping, the semi-active orifice
    range and the valve time constant.

    Attributes:
        piston_area: air piston area ``A_a`` (m²).
        extended_pressure: gas pressure fully extended ``P_ext`` (Pa).
        extended_volume: gas volume fully extended ``V_ext`` (m³).
        polytropic_exponent: ``n``; 1.1 for dynamic compression, 1.0 isothermal.
        hydraulic_area: area ``A_h`` pushing oil through the orifice (m²).
        discharge_coefficient: orifice ``C_d`` (-).
        oil_density: ``ρ`` (kg/m³).
        orifice_area: the passive (fixed) orifice ``A_o`` (m²).
        friction_coefficient: seal friction ``μ_f`` as a fraction of the gas force.
        friction_cutoff_speed: ``v_c`` below which dual friction is viscous (m/s).
        friction_model: ``"single"`` (Coulomb) or ``"dual"`` (Coulomb above ``v_c``,
            viscous below: the paper's better model).  "single" is discontinuous at
            ``ṡ = 0``: once the strut sticks, fixed-step integration chatters there
            and its error falls only linearly with ``max_substep``.
        max_stroke: ``s_max`` where the bottoming stop engages (m).
        stop_stiffness: ``k_stop`` of both end stops (N/m).
        stop_damping: ``c_stop`` of both end stops (N·s/m).
        orifice_area_min: smallest area a semi-active valve can set (m²).
        orifice_area_max: largest area a semi-active valve can set (m²).
        valve_time_constant: first-order lag of the valve (s); 0 is an ideal valve.
    """

    piston_area: float = _PISTON_AREA
    extended_pressure: float = units.from_lbf(5_000.0) / _PISTON_AREA
    extended_volume: float = units.from_in(20.8) * _PISTON_AREA
    polytropic_exponent: float = 1.1
    hydraulic_area: float = _PISTON_AREA
    discharge_coefficient: float = 0.65
    oil_density: float = 850.0
    orifice_area: float = units.from_in2(0.085)
    friction_coefficient: float = 0.10
    friction_cutoff_speed: float = units.from_ft_per_s(1.0)
    friction_model: str = "dual"
    max_stroke: float = units.from_in(14.0)
    stop_stiffness: float = 1.0e8
    stop_damping: float = 1.0e5
    orifice_area_min: float = units.from_in2(0.02)
    orifice_area_max: float = units.from_in2(0.4)
    valve_time_constant: float = 0.002

    def __post_init__(self):
        for name in (
            "piston_area",
            "extended_pressure",
            "extended_volume",
            "hydraulic_area",
            "oil_density",
            "orifice_area",
            "friction_cutoff_speed",
            "max_stroke",
            "stop_stiffness",
            "orifice_area_min",
            "orifice_area_max",
        ):
            _checks.positive(f"StrutParams.{name}", getattr(self, name))
        _checks.within("StrutParams.polytropic_exponent", self.polytropic_exponent, 1.0, 1.67)
        _checks.within("StrutParams.discharge_coefficient", self.discharge_coefficient, 1e-3, 1.0)
        _checks.within("StrutParams.friction_coefficient", self.friction_coefficient, 0.0, 0.99)
        _checks.non_negative("StrutParams.stop_damping", self.stop_damping)
        _checks.non_negative("StrutParams.valve_time_constant", self.valve_time_constant)
        _checks.one_of("StrutParams.friction_model", self.friction_model, FRICTION_MODELS)
        gas_column = self.extended_volume / self.piston_area
        if self.max_stroke >= gas_column:
            raise ValueError(
                f"StrutParams.max_stroke must be shorter than the gas column "
                f"extended_volume / piston_area = {gas_column!r} m, got {self.max_stroke!r}"
            )
        if self.orifice_area_min >= self.orifice_area_max:
            raise ValueError(
                f"StrutParams.orifice_area_min must be below orifice_area_max "
                f"({self.orifice_area_max!r}), got {self.orifice_area_min!r}"
            )

    @property
    def preload(self) -> float:
        """Gas force fully extended, ``P_ext·A_a`` (N)."""
        return self.extended_pressure * self.piston_area


@dataclass(frozen=True)
class TireParams:
    """A linear tire (MODEL.md section 2), in SI units.

    The defaults are **chosen** (the paper gives no tire data): 5,000 lbf/in and
    no damping.  The wheel on this spring rings near 16 Hz.

    Attributes:
        stiffness: ``k_t`` (N/m).
        damping: ``c_t`` (N·s/m).
    """

    stiffness: float = units.from_lbf_per_in(5_000.0)
    damping: float = 0.0

    def __post_init__(self):
        _checks.positive("TireParams.stiffness", self.stiffness)
        _checks.non_negative("TireParams.damping", self.damping)
