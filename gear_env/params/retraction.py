"""Parameters of the F-15-like nose-gear retraction (MODEL.md section 6).

Body axes in the aircraft's plane of symmetry: ``x`` forward, ``z`` up (m).
The leg turns about its trunnion by ``θ`` (rad): 0 down-locked (leg pointing
straight down), increasing as it swings **forward** to the up-lock ``θ_up``,
as the F-15 nose gear does.  A point at distance ``a`` along the leg and
``n`` normal to it (forward when down-locked) sits at
``trunnion + a·(sin θ, −cos θ) + n·(cos θ, sin θ)``.

The paper built its geometry from Boeing drawings that were not published;
every value here is **chosen** to be F-15-like, from public figures where they
exist (the F-15 nose tire is a 22 × 6.6-10, about 0.56 m across and 0.17 m
wide; hydraulic systems run at 3,000 psi; a hydraulic gear retracts in about
6 to 10 s: F-14 9 s, T-45 about 10 s) and from proportion elsewhere.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from gear_env import units
from gear_env.params import _checks
from gear_env.params.actuator import ActuatorParams, matching_port_area

# Slowest admissible |dℓ/dθ| (m/rad) over the path: below it the actuator
# would need a force 1000 times the leg torque per metre.
MIN_LENGTH_RATE = 1.0e-3
#: Shortest admissible actuator stroke from the down-lock to the up-lock (m).  A retraction actuator strokes
#: tens of centimetres (0.42 m by default); at a few millimetres the stroke is of the order of the down-lock
#: stop's deflection at rest, and the stroke observation's scale (the full stroke) degenerates.
MIN_FULL_STROKE = 0.01

#: The F-15's limit manoeuvre load factor (7.33 g, public): the up-lock's design limit torque is the stowed leg's
#: weight moment at this load factor (:func:`gear_env.physics.retraction.lock_torque_limit`).
LOCK_LIMIT_LOAD_FACTOR = 7.33


@dataclass(frozen=True)
class RetractionGeometry:
    """Linkage, bodies and end stops of the nose gear, in SI units (all **chosen**, F-15-like).

    The bodies are circular rods of constant diameter along the leg, solid
    except the main strut, which is a tube (the paper's assumptions); the axle
    is a solid rod parallel to the trunnion axis; the wheel with its tire is a
    uniform disc.  Defaults: a 1.0 m steel outer cylinder of 5 in outside and
    4 in inside diameter below the trunnion, a 0.35 m solid steel piston of
    3.5 in below it to the axle (1.35 m from the trunnion), a 30 kg wheel and
    tire of 0.28 m radius (22 in tire).  The actuator runs from an airframe
    point 1.0 m ahead of and 0.35 m above the trunnion to the leg 0.30 m below
    it: 1.19 m long down-locked, 0.77 m up-locked (0.42 m of stroke), pulling
    the leg forward; its lever arm ``|dℓ/dθ|`` is 0.25 m/rad down-locked,
    0.30 m/rad at most (36°) and 0.10 m/rad up-locked.  The up-lock at 95°
    stows the leg just past horizontal.

    In service (MODEL.md section 9, ``Retraction-v1``; every field below
    defaults to the v0 behaviour):

    * ``latch``: the up-lock hook captures the leg the first time ``θ ≥ θ_up``
      and from then on holds it both ways, a bilateral spring-damper about
      ``θ_up`` (``lock_stiffness``, ``lock_damping``) in place of the one-sided
      up-lock stop.  Defaults (**chosen**): a hook engaging a roller on the
      strut 1 m from the trunnion, 5,000 N/mm with its fitting and the frame
      (``5e6`` N·m/rad: 1.2 mm at the roller under the design limit torque),
      and ``4e3`` N·m·s/rad, a damping ratio of about 0.09 on the leg's inertia
      (steel on steel, little damping).  ``lock_torque_limit``: the hook's
      design limit torque (N·m); ``None`` takes the stowed leg's weight moment
      at the F-15's limit load factor, ``m·d·g·7.33`` (5.94 kN·m by default;
      :func:`gear_env.physics.retraction.lock_torque_limit`).
    * ``chamber_dead_volume``: with a value (m³), the two chambers of the
      actuator follow the stroke, ``V_1 = V_d + c_y·y`` (the chamber that fills
      as the leg retracts) and ``V_2 = V_d + c_y·(y_up − y)``, and the oil
      column's stiffness is ``K_B·c_y²·(1/V_1 + 1/V_2)`` instead of
      ``K_B·c_y²/V`` with the actuator's fixed ``chamber_volume``; ``V_d`` is
      each chamber's volume at its end of the linkage's stroke (ports, end
      clearance and the line to the valve).  ``None`` (v0): the fixed volume.
      :func:`matching_dead_volume` gives the ``V_d`` that keeps the fixed
      model's total oil volume.

    Attributes:
        trunnion_x, trunnion_z: trunnion (pivot) position (m).
        airframe_attach_x, airframe_attach_z: actuator's airframe end (m).
        leg_attach_distance: actuator's leg end, distance along the leg from
            the trunnion (m).
        leg_attach_offset: actuator's leg end, offset normal to the leg (m,
            forward when down-locked).
        strut_length: main strut (outer cylinder), from the trunnion down (m).
        strut_outer_diameter, strut_inner_diameter: the tube (m).
        strut_density: (kg/m³).
        piston_length: solid piston below the strut, down to the axle (m).
        piston_diameter: (m).
        piston_density: (kg/m³).
        axle_length: lateral length of the axle (m).
        axle_diameter: (m).
        axle_density: (kg/m³).
        wheel_mass: wheel and tire (kg).
        wheel_radius: (m).
        up_lock_angle: ``θ_up`` (rad), in (0, π).
        stop_stiffness: torsional stiffness of the down-lock and up-lock stops (N·m/rad).
        stop_damping: their damping (N·m·s/rad).
        latch: the up-lock hook captures and holds the leg (``False``: the v0 one-sided stop).
        lock_stiffness: the latched hook's torsional stiffness about ``θ_up`` (N·m/rad).
        lock_damping: its damping (N·m·s/rad).
        lock_torque_limit: the hook's design limit torque (N·m); ``None``: ``m·d·g·`` :data:`LOCK_LIMIT_LOAD_FACTOR`.
        chamber_dead_volume: ``V_d`` of each actuator chamber (m³); ``None``: the actuator's fixed volume (v0).
    """

    trunnion_x: float = 0.0
    trunnion_z: float = 0.0
    airframe_attach_x: float = 1.0
    airframe_attach_z: float = 0.35
    leg_attach_distance: float = 0.30
    leg_attach_offset: float = 0.0
    strut_length: float = 1.0
    strut_outer_diameter: float = units.from_in(5.0)
    strut_inner_diameter: float = units.from_in(4.0)
    strut_density: float = 7850.0
    piston_length: float = 0.35
    piston_diameter: float = units.from_in(3.5)
    piston_density: float = 7850.0
    axle_length: float = 0.20
    axle_diameter: float = 0.05
    axle_density: float = 7850.0
    wheel_mass: float = 30.0
    wheel_radius: float = 0.28
    up_lock_angle: float = math.radians(95.0)
    stop_stiffness: float = 1.0e6
    stop_damping: float = 1.0e4
    latch: bool = False
    # MODEL.md 9 names these two retraction.lock_stiffness and retraction.lock_damping; the config has no
    # `retraction` group, and the hook belongs beside the up-lock angle and the stop it replaces.
    lock_stiffness: float = 5.0e6
    lock_damping: float = 4.0e3
    lock_torque_limit: float | None = None
    chamber_dead_volume: float | None = None

    def __post_init__(self):
        for name in ("trunnion_x", "trunnion_z", "airframe_attach_x", "airframe_attach_z", "leg_attach_offset"):
            _checks.finite(f"RetractionGeometry.{name}", getattr(self, name))
        for name in (
            "leg_attach_distance",
            "strut_length",
            "strut_outer_diameter",
            "strut_density",
            "piston_length",
            "piston_diameter",
            "piston_density",
            "axle_length",
            "axle_diameter",
            "axle_density",
            "wheel_mass",
            "wheel_radius",
            "stop_stiffness",
        ):
            _checks.positive(f"RetractionGeometry.{name}", getattr(self, name))
        _checks.non_negative("RetractionGeometry.strut_inner_diameter", self.strut_inner_diameter)
        _checks.non_negative("RetractionGeometry.stop_damping", self.stop_damping)
        object.__setattr__(self, "latch", _checks.flag("RetractionGeometry.latch", self.latch))
        _checks.positive("RetractionGeometry.lock_stiffness", self.lock_stiffness)
        _checks.non_negative("RetractionGeometry.lock_damping", self.lock_damping)
        for name in ("lock_torque_limit", "chamber_dead_volume"):
            if getattr(self, name) is not None:
                _checks.positive(f"RetractionGeometry.{name}", getattr(self, name))
        if self.leg_attach_distance > self.axle_distance:
            raise ValueError(
                f"RetractionGeometry.leg_attach_distance must be on the leg, at most its length to the axle "
                f"({self.axle_distance!r} m), got {self.leg_attach_distance!r}"
            )
        if self.strut_inner_diameter >= self.strut_outer_diameter:
            raise ValueError(
                f"RetractionGeometry.strut_inner_diameter must be below strut_outer_diameter "
                f"({self.strut_outer_diameter!r} m), got {self.strut_inner_diameter!r}"
            )
        _checks.finite("RetractionGeometry.up_lock_angle", self.up_lock_angle)
        if not 0.0 < self.up_lock_angle < math.pi:
            raise ValueError(f"RetractionGeometry.up_lock_angle must lie in (0, π), got {self.up_lock_angle!r}")
        theta = np.linspace(0.0, self.up_lock_angle, 2001)
        length, rate = _length_and_rate(self, theta)
        attach = (
            f"airframe_attach=({self.airframe_attach_x!r}, {self.airframe_attach_z!r}) m, "
            f"leg_attach=({self.leg_attach_distance!r}, {self.leg_attach_offset!r}) m"
        )
        if length.min() <= 1e-3:
            raise ValueError(
                f"RetractionGeometry.airframe_attach_x/airframe_attach_z: the actuator's ends meet at "
                f"θ = {float(theta[length.argmin()])!r} rad ({attach})"
            )
        worst = rate.argmax()
        if rate[worst] > -MIN_LENGTH_RATE:
            raise ValueError(
                f"RetractionGeometry.airframe_attach_x/airframe_attach_z/leg_attach_distance/leg_attach_offset: "
                f"dℓ/dθ must stay below −{MIN_LENGTH_RATE} m/rad on [0, up_lock_angle] (retraction shortens the "
                f"actuator, never singular), got {float(rate[worst])!r} m/rad at θ = {float(theta[worst])!r} rad "
                f"({attach})"
            )
        stroke = float(length[0] - length[-1])
        if stroke < MIN_FULL_STROKE:
            raise ValueError(
                f"RetractionGeometry.up_lock_angle: the actuator's stroke to the up-lock must be at least "
                f"{MIN_FULL_STROKE} m, got {stroke!r} m at up_lock_angle {self.up_lock_angle!r} rad"
            )

    @property
    def axle_distance(self) -> float:
        """Trunnion to axle, ``strut_length + piston_length`` (m)."""
        return self.strut_length + self.piston_length


def _length_and_rate(geometry, theta):
    """``ℓ(θ)`` and ``dℓ/dθ`` in plain NumPy, for validation only.

    The same closed form as :func:`gear_env.physics.retraction.actuator_length_rate`
    (``ℓ·ℓ' = −A·B'`` with ``A`` the airframe point and ``B`` the leg point relative
    to the trunnion); kept here so that making a config does not compile kernels.
    """
    ax = geometry.airframe_attach_x - geometry.trunnion_x
    az = geometry.airframe_attach_z - geometry.trunnion_z
    a, n = geometry.leg_attach_distance, geometry.leg_attach_offset
    s, c = np.sin(theta), np.cos(theta)
    bx, bz = a * s + n * c, -a * c + n * s
    length = np.hypot(bx - ax, bz - az)
    rate = -(ax * (a * c - n * s) + az * (a * s + n * c)) / np.maximum(length, 1e-300)
    return length, rate


@dataclass(frozen=True)
class RetractionLoads:
    """Flight condition and dissipative loads during retraction, in SI units (all **chosen**).

    Defaults: climb-out just after take-off, 12° nose-up at 1 g, 80 m/s
    (155 kt, well below the F-15's gear-limit speed) at sea level.  Drag: the
    leg as a cylinder in cross flow (``C_d`` 1.0 with its fittings, frontal area
    strut diameter × trunnion-to-axle length, spread uniformly along it, acting
    on the flow normal to the leg); the wheel as a bluff body (``C_d`` 0.6 on
    tire width × diameter) at the axle.  Hinge friction: 20 N·m·s/rad viscous
    and 50 N·m Coulomb, smoothed to viscous below 0.02 rad/s like the strut's
    dual friction.  The paper lumped friction and drag into one viscous term.

    Attributes:
        pitch_attitude: nose-up pitch ``γ`` (rad); gravity turns aft by it in body axes.
        load_factor: ``n``, multiplies gravity (the paper folds acceleration into gravity).
        airspeed: ``V`` (m/s); the relative wind blows aft along body ``x``.
        air_density: ``ρ_air`` (kg/m³).
        leg_drag_coefficient: ``C_d`` of the leg in cross flow (-).
        leg_frontal_area: projected area of the leg normal to its axis (m²),
            spread uniformly from the trunnion to the axle.
        wheel_drag_coefficient: ``C_d`` of wheel and tire (-).
        wheel_frontal_area: (m²).
        hinge_viscous: viscous hinge friction (N·m·s/rad).
        hinge_coulomb: Coulomb hinge friction torque (N·m).
        hinge_cutoff_rate: rate below which the Coulomb torque is viscous (rad/s).
        piston_weight: the actuator's piston and rod (``actuator.mass``) also weigh: their weight
            component along the actuator's axis, ``M_a·g·n·(ĝ·û)`` with ``û`` the direction the rod moves
            as the stroke grows, acts on the stroke (MODEL.md section 9; ``False``, v0: inertia only).
    """

    pitch_attitude: float = math.radians(12.0)
    load_factor: float = 1.0
    airspeed: float = 80.0
    air_density: float = 1.225
    leg_drag_coefficient: float = 1.0
    leg_frontal_area: float = units.from_in(5.0) * 1.35
    wheel_drag_coefficient: float = 0.6
    wheel_frontal_area: float = 0.17 * 0.56
    hinge_viscous: float = 20.0
    hinge_coulomb: float = 50.0
    hinge_cutoff_rate: float = 0.02
    piston_weight: bool = False

    def __post_init__(self):
        _checks.within("RetractionLoads.pitch_attitude", self.pitch_attitude, -0.5 * math.pi, 0.5 * math.pi)
        _checks.within("RetractionLoads.load_factor", self.load_factor, 0.0, 10.0)
        for name in (
            "airspeed",
            "leg_drag_coefficient",
            "leg_frontal_area",
            "wheel_drag_coefficient",
            "wheel_frontal_area",
            "hinge_viscous",
            "hinge_coulomb",
        ):
            _checks.non_negative(f"RetractionLoads.{name}", getattr(self, name))
        _checks.positive("RetractionLoads.air_density", self.air_density)
        _checks.positive("RetractionLoads.hinge_cutoff_rate", self.hinge_cutoff_rate)
        object.__setattr__(self, "piston_weight", _checks.flag("RetractionLoads.piston_weight", self.piston_weight))


def retraction_actuator(geometry: RetractionGeometry | None = None) -> ActuatorParams:
    """A realistic retraction actuator for ``geometry`` (all **chosen**).

    1.5 in² piston (stall force 20 kN at 3,000 psi, about twice the
    largest force of the default retraction); 0.075 m/s at full input and no
    load, so the 0.42 m stroke takes about 6.4 s under load; oil at an effective
    1 GPa (oil and hoses) in 3.3e-4 m³ (Merritt's ``V_t/4``: two chambers of
    the stroke plus lines), a 5 kg piston and rod, light seal damping, no load
    spring; ``c_p`` the slope of the orifice law at a typical load (flow gain /
    twice the supply).  ``initial_length`` is the linkage's down-locked length.
    """
    geometry = RetractionGeometry() if geometry is None else geometry
    piston_area = units.from_in2(1.5)
    flow_gain = 0.075 * piston_area
    supply = units.from_psi(3000.0)
    length, _ = _length_and_rate(geometry, np.array([0.0]))
    return ActuatorParams(
        flow_gain=flow_gain,
        flow_pressure_coefficient=flow_gain / (2.0 * supply),
        leakage_coefficient=1.0e-13,
        piston_area=piston_area,
        chamber_volume=3.3e-4,
        bulk_modulus=1.0e9,
        mass=5.0,
        damping=200.0,
        load_stiffness=0.0,
        load_force=0.0,
        supply_pressure=supply,
        model="compressible",
        port_area=matching_port_area(flow_gain, supply),
        initial_length=float(length[0]),
    )


def full_stroke(geometry: RetractionGeometry) -> float:
    """``y_up = ℓ(0) − ℓ(θ_up)`` (m), the linkage's stroke from the down-lock to the up-lock."""
    length, _ = _length_and_rate(geometry, np.array([0.0, geometry.up_lock_angle]))
    return float(length[0] - length[1])


def matching_dead_volume(geometry: RetractionGeometry, actuator: ActuatorParams) -> float:
    """The chamber dead volume ``V_d`` (m³) that keeps the fixed-volume model's oil: ``(4·V − c_y·y_up)/2``.

    The fixed model's ``V`` is Merritt's ``V_t/4`` of a symmetric cylinder, ``V_t`` the total volume of both
    chambers and their lines; split into two chambers that follow the stroke, each holds ``V_d`` at its end of
    the stroke, and at mid-stroke the column is as stiff as the fixed model's.
    """
    volume = 0.5 * (4.0 * actuator.chamber_volume - actuator.piston_area * full_stroke(geometry))
    if volume <= 0.0:
        raise ValueError(
            f"actuator.chamber_volume ({actuator.chamber_volume!r} m³) is below the swept volume's quarter; "
            "no dead volume matches it"
        )
    return volume


@dataclass(frozen=True)
class RetractionConfig:
    """Everything that defines one retraction simulation.

    Attributes:
        geometry: linkage, bodies and stops.
        loads: flight condition, drag and hinge friction.
        actuator: the servo-hydraulic actuator ("compressible" or "turbulent";
            the "simple" model is a prescribed velocity, which the
            constant-velocity retraction covers).  Its ``initial_length`` is
            not used: the linkage sets the length.
        nominal_time: time of the constant-velocity retraction that defines the
            reference path ``F_ref(y)`` (s).
        duration: simulated time of an actuator-driven retraction (s).
        time_step: sampling and control period (s): the servo input is held
            over a step and trajectories are recorded at this step.
        max_substep: the largest RK4 step (s).
        reference_table: optional measured path ``((y_0, y_1, ...), (F_0, F_1, ...))``
            of stroke (m, increasing) and actuator force (N) to use instead of
            the computed constant-velocity path.
    """

    geometry: RetractionGeometry = field(default_factory=RetractionGeometry)
    loads: RetractionLoads = field(default_factory=RetractionLoads)
    actuator: ActuatorParams = field(default_factory=retraction_actuator)
    nominal_time: float = 7.0
    duration: float = 12.0
    time_step: float = 0.01
    max_substep: float = 1.0e-3
    reference_table: tuple | None = None

    def __post_init__(self):
        for name, kind in (
            ("geometry", RetractionGeometry),
            ("loads", RetractionLoads),
            ("actuator", ActuatorParams),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"RetractionConfig.{name} must be a {kind.__name__}, got {getattr(self, name)!r}")
        if self.actuator.model == "simple":
            raise ValueError(
                "RetractionConfig.actuator.model must be 'compressible' or 'turbulent' (the simple model is the "
                "constant-velocity retraction), got 'simple'"
            )
        for name in ("nominal_time", "duration", "time_step", "max_substep"):
            _checks.positive(f"RetractionConfig.{name}", getattr(self, name))
        if self.time_step > min(self.duration, self.nominal_time):
            raise ValueError(
                f"RetractionConfig.time_step must not exceed duration or nominal_time, got {self.time_step!r}"
            )
        if self.reference_table is not None:
            try:
                stroke, force = (np.asarray(column, dtype=float) for column in self.reference_table)
            except (TypeError, ValueError) as error:
                raise ValueError(
                    f"RetractionConfig.reference_table must be two sequences (stroke, force), got "
                    f"{self.reference_table!r}"
                ) from error
            for column in self.reference_table:
                for value in column:  # numbers, not the strings or flags that float() converts
                    _checks.finite("RetractionConfig.reference_table values", value)
            if stroke.ndim != 1 or stroke.shape != force.shape or stroke.size < 2:
                raise ValueError(
                    f"RetractionConfig.reference_table must hold two equal 1-D sequences of at least 2 values, "
                    f"got shapes {stroke.shape} and {force.shape}"
                )
            if not (np.all(np.isfinite(stroke)) and np.all(np.isfinite(force)) and np.all(np.diff(stroke) > 0.0)):
                raise ValueError(
                    "RetractionConfig.reference_table must be finite with strictly increasing stroke, got "
                    f"{self.reference_table!r}"
                )
            if stroke[0] < 0.0:
                # A stroke is the actuator's travel from rest, and the last one scales the observation.
                raise ValueError(
                    f"RetractionConfig.reference_table's strokes must be non-negative, got {self.reference_table!r}"
                )
            if not np.any(force != 0.0):
                # The path's peak |F| scales the observation and the peak limit.
                raise ValueError(
                    f"RetractionConfig.reference_table needs a non-zero force, got {self.reference_table!r}"
                )
