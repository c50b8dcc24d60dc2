"""Classical controllers of the actuator-driven nose-gear retraction (:mod:`gear_env.envs.retraction`).

Both are designed on the **nominal** :class:`gear_env.params.RetractionConfig` only (the randomized
plants of the benchmark's suites are never seen), with python-control on the linearized coupled
model: :func:`design_model` wraps the core's :func:`gear_env.physics.retraction.retraction_derivatives`
in a ``control.nlsys`` (states ``θ, θ̇, P_L``; input the servo signal ``x``; outputs the actuator
force ``F`` and the stroke ``y``), :func:`operating_point` finds with ``find_operating_point`` the
point of the constant-velocity retraction at a given time (``θ``, ``θ̇`` fixed, ``θ̈`` that of the
path, ``Ṗ_L = 0``; load pressure and servo input solved for) and ``linearize`` gives the model there.

The plant seen from the valve (mid-stroke, nominal)::

    F/x ≈ 2.13e5·(s² + 0.36 s − 0.43) / (s³ + 6.2 s² + 2584 s − 64)   N per unit input

a lightly damped hydraulic mode (the oil column on the leg's inertia, 51 rad/s, ζ 0.06, falling to
24 rad/s at the up-lock as the lever arm shrinks), a high-frequency gain ``c_y·c_x·K_B/V`` (N/s)
and nearly cancelling slow zeros and pole (the force is set by the load: the valve sets the speed,
so it changes the force only through the inertia and the speed-dependent drag and friction).
Force (pressure) feedback is therefore the classical way to damp the hydraulic mode, and
the feed-forward sets the speed.

Common feed-forward (both laws): the quasi-static servo input that makes the design speed
``ẏ_ref`` against the measured reference force, from the valve and continuity equations at
``Ṗ_L = 0``: ``x_ff = (c_y·ẏ_ref + (c_p + L_leak)·P_ref)/c_x`` with ``P_ref = (F_ref + B·ẏ_ref)/c_y``.
The design speed is the full stroke over :data:`DESIGN_TIME_FRACTION` of the nominal time (the
start-up and the load near the up-lock cost time; full input takes 6.37 s, the target is 7 s);
the force reference and its preview come from the observation (the episode's own path).

* ``pid``: PID on the force error ``e = F_ref(y) − F``, see :class:`RetractionPID`.
* ``lqr``: gain-scheduled discrete LQR with integral action on the force error, see
  :class:`RetractionLQR`.
* ``lqr_cushion``: the LQR with an end-of-stroke cushion for ``Retraction-v1``'s latching up-lock (the leg
  arrives at the hook at a rate sized from the hook's impact gain), see :class:`RetractionCushionLQR`.
"""

import functools
import math
import warnings
from dataclasses import replace

import numpy as np

from baselines.controller import Controller, register
from gear_env.params.retraction import RetractionConfig
from gear_env.physics import retraction as rt
from gear_env.registry import spec

ENV = "Retraction"
# Observation columns the laws read (6-10: the path's previews, the time and the peak force).
_ANGLE, _RATE, _STROKE, _FORCE, _PRESSURE, _REF = range(6)

#: The design speed covers the stroke in this fraction of the nominal time.
DESIGN_TIME_FRACTION = 0.96
#: Times of the constant-velocity retraction (fractions of the nominal time) where the LQR is designed.
SCHEDULE = (0.02, 0.15, 0.3, 0.45, 0.6, 0.72, 0.82, 0.9, 0.96)


def observation_scales(config: RetractionConfig) -> dict:
    """Deprecated: the environment's calibration is :func:`gear_env.envs.retraction.observation_scales`
    (``gear_env.registry.spec("Retraction").observation_scales``); this alias goes in the next version."""
    warnings.warn(
        "baselines.retraction.observation_scales is deprecated; use gear_env.envs.retraction.observation_scales",
        DeprecationWarning,
        stacklevel=2,
    )
    return spec(ENV).observation_scales(config)


def design_model(config: RetractionConfig):
    """The coupled leg and actuator as a python-control ``nlsys`` around the core's derivative kernel.

    States ``theta, omega, P`` (rad, rad/s, Pa; the energy bookkeeping state dropped), input ``x``
    (servo signal), outputs ``F`` (actuator force, N) and ``y`` (stroke, m).
    """

    def output(full, params, u):
        force, stroke, _ = rt.actuator_force(full, params, u)
        return np.array([force, stroke])

    return _leg_model(config, output, ["F", "y"], "retraction")


def _leg_model(config: RetractionConfig, output, outputs: list, name: str, lock_time: float = 0.0):
    """A python-control ``nlsys`` of states ``theta, omega, P`` and input ``x`` around the core's derivative kernel
    (the other state columns held: ``lock_time`` as given, the energy bookkeeping at 0); ``output(full_state,
    params, u)`` gives the ``outputs``."""
    import control

    params = rt.pack_retraction(config)
    full = np.zeros(len(rt.RETRACTION_STATE))
    full[rt.LOCK_TIME] = lock_time
    out = np.zeros(len(rt.RETRACTION_STATE))

    def update(t, x, u, p):
        full[:3] = x
        rt.retraction_derivatives(full, params, np.asarray(u, dtype=float), out)
        return out[:3].copy()

    def output_of(t, x, u, p):
        full[:3] = x
        return output(full, params, np.asarray(u, dtype=float))

    return control.nlsys(update, output_of, states=["theta", "omega", "P"], inputs=["x"], outputs=outputs, name=name)


@functools.lru_cache(maxsize=64)
def operating_point(config: RetractionConfig, fraction: float):
    """Operating point and linearization at ``fraction`` of the nominal constant-velocity retraction.

    ``find_operating_point`` with ``θ`` and ``θ̇`` fixed at the path's, ``θ̈`` the path's and
    ``Ṗ_L = 0``, the load pressure and the servo input free.  Returns ``(op, StateSpace)``.
    """
    import control

    sys = design_model(config)
    a = config.actuator
    cv = rt.constant_velocity_retraction(config, np.array([fraction * config.nominal_time]))
    theta, omega, alpha = (float(cv[k][0]) for k in ("angle", "angle_rate", "angle_acceleration"))
    speed, force = float(cv["stroke_rate"][0]), float(cv["actuator_force"][0])
    pressure = (force + a.damping * speed) / a.piston_area
    guess = (a.piston_area * speed + (a.flow_pressure_coefficient + a.leakage_coefficient) * pressure) / a.flow_gain
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # python-control counts the fixed states as constraints
        op = control.find_operating_point(
            sys, [theta, omega, pressure], [guess], ix=[0, 1], derivs=[omega, alpha, 0.0], idx=[1, 2]
        )
    return op, control.linearize(sys, op.states, op.inputs)


class RetractionController(Controller):
    """Base: decodes the observation to SI and computes the quasi-static feed-forward.

    Args:
        config: the nominal retraction.
        scales: the observation calibration (default :func:`gear_env.envs.retraction.observation_scales` of
            ``config``).
    """

    env_name = ENV
    obs_dim = 11

    def __init__(self, config: RetractionConfig, scales: dict | None = None, time_fraction=None):
        super().__init__(config, scales)
        self.time_fraction = DESIGN_TIME_FRACTION if time_fraction is None else time_fraction
        a = config.actuator
        self.cx, self.cy = a.flow_gain, a.piston_area
        self.cpl = a.flow_pressure_coefficient + a.leakage_coefficient
        self.damping = a.damping
        self.dt = config.time_step
        self.speed = self.scales["stroke"] / (self.time_fraction * config.nominal_time)
        p = rt.pack_retraction(config)
        self._linkage = (p[rt.ATTACH_X], p[rt.ATTACH_Z], p[rt.LEG_ATTACH_DISTANCE], p[rt.LEG_ATTACH_OFFSET])
        # Momentum (N·s) the leg and piston take at the design speed: the impulse of F − F_load at the start.
        lever0 = float(self.lever(0.0))
        self.momentum = (p[rt.LEG_INERTIA] / lever0**2 + a.mass) * self.speed

    def decode(self, obs: np.ndarray) -> dict:
        sc = self.scales
        return {
            "angle": obs[:, _ANGLE] * sc["angle"],
            "angle_rate": obs[:, _RATE] * sc["angle_rate"],
            "stroke": obs[:, _STROKE] * sc["stroke"],
            "force": obs[:, _FORCE] * sc["force"],
            "pressure": obs[:, _PRESSURE] * sc["pressure"],
            "reference": obs[:, _REF] * sc["force"],
        }

    def feed_forward(self, reference: np.ndarray, speed=None) -> np.ndarray:
        """``x_ff``: the servo input making the stroke speed ``speed`` (m/s; default the design speed) against
        ``reference`` (N) at ``Ṗ_L = 0``."""
        speed = self.speed if speed is None else speed
        pressure = (reference + self.damping * speed) / self.cy
        return (self.cy * speed + self.cpl * pressure) / self.cx

    def lever(self, angle: np.ndarray) -> np.ndarray:
        """``dℓ/dθ`` (m/rad, negative) of the nominal linkage."""
        return rt.actuator_length_rate(angle, *self._linkage)


# PID ----------------------------------------------------------------------------------------------------

#: Phase margin (deg) the PID's proportional gain is chosen for, at the hydraulic crossover, mid-stroke.
PID_PHASE_MARGIN = 55.0
#: Integral corner as a fraction of the crossover.
PID_INTEGRAL_RATIO = 0.01


def _high_frequency_margin(loop, dt):
    """``(crossover rad/s, phase margin deg)`` of a discrete loop at its highest gain crossover below Nyquist."""
    import control

    omega = np.geomspace(5.0, 0.999 * math.pi / dt, 4000)
    response = control.frequency_response(loop, omega)
    gain = np.abs(response.complex).reshape(-1)
    cross = np.flatnonzero((gain[:-1] >= 1.0) & (gain[1:] < 1.0))
    if cross.size == 0:
        return math.nan, math.nan
    j = cross[-1]
    phase = np.angle(response.complex.reshape(-1)[j], deg=True)
    return float(omega[j]), float(180.0 + phase if phase < 0 else phase - 180.0)


@functools.lru_cache(maxsize=32)
def pid_design(config: RetractionConfig) -> dict:
    """Gains and margins of :class:`RetractionPID` (python-control, the discrete loop at the control period).

    ``G(z)``: ``c2d`` (zero-order hold, 10 ms) of the force response ``F/x`` of the model linearized
    mid-stroke (:func:`operating_point` at half the nominal time).  The controller
    ``C(z) = K_p + K_i·Δt/(z − 1)`` (the integral of past errors, as implemented).  ``K_p`` is
    bisected so that the phase margin at the (hydraulic, high-frequency) gain crossover is
    :data:`PID_PHASE_MARGIN`; ``K_i = K_p·ω_c·`` :data:`PID_INTEGRAL_RATIO` (the integral corner two
    decades below the crossover: it trims slow load errors without turning into the velocity
    feedback that an integral of force error is on this plant, ``∫(F − F_load) dt = M·ẏ``).
    No derivative: at 10 ms a derivative of the force error adds gain near Nyquist faster than it
    adds phase (``K_d = 0.004·K_p`` already cuts the stability margin from 0.46 to 0.02).
    Margins (``control.stability_margins``, gain crossover, the stability margin ``sm`` = distance of
    the Nyquist curve to −1) are checked at every :data:`SCHEDULE` point.
    """
    import control

    dt = config.time_step
    z = control.tf([1.0, 0.0], [1.0], dt)
    _, lin = operating_point(config, 0.5)
    plant = control.c2d(control.ss2tf(lin[0, 0]), dt, "zoh")
    low, high = 1e-6, 1e-2
    for _ in range(60):
        kp = math.sqrt(low * high)
        _, pm = _high_frequency_margin(kp * plant, dt)
        low, high = (kp, high) if pm > PID_PHASE_MARGIN else (low, kp)
    kp = math.sqrt(low * high)
    crossover, pm = _high_frequency_margin(kp * plant, dt)
    ki = kp * crossover * PID_INTEGRAL_RATIO
    controller = kp + ki * dt / (z - 1.0)
    margins = []
    for f in SCHEDULE:
        _, lin = operating_point(config, f)
        loop = controller * control.c2d(control.ss2tf(lin[0, 0]), dt, "zoh")
        gm, _, sm, _, _, _ = control.stability_margins(loop)
        wc, pm_f = _high_frequency_margin(loop, dt)
        poles = control.poles(control.feedback(loop, 1))
        margins.append(
            {"fraction": f, "crossover": wc, "phase_margin": pm_f, "stability_margin": float(sm),
             "gain_margin": float(gm), "max_pole": float(np.abs(poles).max())}
        )  # fmt: skip
    return {"kp": kp, "ki": ki, "kd": 0.0, "crossover": crossover, "phase_margin": pm, "margins": margins}


@register(ENV)
class RetractionPID(RetractionController):
    """PID on the actuator-force error with the quasi-static feed-forward.

    What: ``x = x_ff + K_p·e + K_i·∫e dt + K_d·ė``, ``e = F_ref(y) − F`` (both measured: the load cell
    and the reference the observation carries), ``x_ff`` the quasi-static input of the design speed
    (module docs).  Why: force (pressure) feedback is the classical damper of the hydraulic mode,
    and the force error is the task.  How (:func:`pid_design`): on the nominal model linearized
    mid-stroke, discretized at 10 ms, ``K_p`` for a 55° phase margin at the hydraulic crossover,
    ``K_i`` two decades below it, no derivative.  Nominal: ``K_p`` = 4.99e-4 /N (a 2 kN error
    opens the valve fully), crossover 131 rad/s, ``K_i`` = 6.5e-4 /(N·s); over the :data:`SCHEDULE`
    the hydraulic crossover stays 117–131 rad/s with 55–59° of phase margin
    (``pid_design(config)["margins"]``).  Caveats of the linear check: the ``stability_margin``
    dips to 0.01 at 72 % of the path through a low-frequency crossing of the nearly cancelling slow
    zeros and pole, and mid-stroke one closed-loop pole sits at |z| 1.0018 (the slow divergence of
    gravity past the vertical, time constant about 5 s, which force feedback does not act on; the
    feed-forward and the 7 s horizon make it harmless).
    The integrator is preloaded with the momentum ``M_eff·ẏ_ref`` (N·s) the start must give the
    leg (so that accelerating it does not wind the integral into a brake) and is frozen while the
    valve saturates in the error's direction (anti-windup).
    """

    name = "pid"

    def __init__(self, config: RetractionConfig, scales: dict | None = None, kp=None, ki=None, kd=None,
                 time_fraction=None):  # fmt: skip
        super().__init__(config, scales, time_fraction)
        design = pid_design(config) if kp is None or ki is None or kd is None else {}
        self.kp = design["kp"] if kp is None else kp
        self.ki = design["ki"] if ki is None else ki
        self.kd = design["kd"] if kd is None else kd

    def _reset_state(self, n):
        self._s_integral = np.full(n, self.momentum)
        self._s_error = np.full(n, np.nan)

    def _act(self, obs):
        x = self.decode(obs)
        e = x["reference"] - x["force"]
        previous = np.where(np.isnan(self._s_error), e, self._s_error)
        self._s_error = e
        u = self.feed_forward(x["reference"]) + self.kp * e + self.ki * self._s_integral
        u = u + self.kd * (e - previous) / self.dt
        free = ~(((u >= 1.0) & (e > 0.0)) | ((u <= -1.0) & (e < 0.0)))
        self._s_integral = self._s_integral + np.where(free, e * self.dt, 0.0)
        return u[:, None]


# LQR ----------------------------------------------------------------------------------------------------

#: Bryson weights of the LQR: force error (N), stroke-speed error (m/s), force-error integral (N·s), input.
LQR_WEIGHTS = {"force": 30.0, "speed": 0.03, "integral": 30.0, "input": 1.0}


@functools.lru_cache(maxsize=32)
def lqr_schedule(config: RetractionConfig, time_fraction: float, weights: tuple) -> dict:
    """Scheduled gains of :class:`RetractionLQR`: ``{"angles", "gains", "continuous_gains", "poles"}``.

    At each :data:`SCHEDULE` point of the design-speed retraction (the nominal config with the
    nominal time times ``time_fraction``), ``linearize`` gives ``(A, B, C, D)`` in
    ``(θ, θ̇, P_L)``; the angle is the scheduling variable, not a state (the path is followed in
    stroke, not in time), so the model keeps ``(θ̇, P_L)`` and adds the integral ``z`` of the force
    error ``F − F_ref``.  Weights (Bryson): ``Q = C_Fᵀ C_F/F_tol² + c_vᵀ c_v/v_tol² + e_zᵀ e_z/z_tol²``
    (force error, stroke speed ``−ℓ'·θ̇``, integral), ``R = 1/x_tol²``.  ``control.lqr`` on the
    continuous model (reported) and ``control.dlqr`` on its ``control.c2d`` (zero-order hold at the
    control period; used online).
    """
    import control

    force_tol, speed_tol, integral_tol, input_tol = weights
    design = replace(config, nominal_time=time_fraction * config.nominal_time)
    angles, gains, continuous, poles = [], [], [], []
    for f in SCHEDULE:
        op, lin = operating_point(design, f)
        a, b = lin.A[1:, 1:], lin.B[1:, :]
        c, d = lin.C[[0], 1:], lin.D[[0], :]
        aa = np.block([[a, np.zeros((2, 1))], [c, np.zeros((1, 1))]])
        ba = np.vstack([b, d])
        lever = float(rt.linkage(op.states[0], rt.pack_retraction(config))[1])
        c_force = np.hstack([c, [[0.0]]])
        c_speed = np.array([[-lever, 0.0, 0.0]])
        c_int = np.array([[0.0, 0.0, 1.0]])
        q = c_force.T @ c_force / force_tol**2 + c_speed.T @ c_speed / speed_tol**2 + c_int.T @ c_int / integral_tol**2
        r = np.array([[1.0 / input_tol**2]])
        kc, _, _ = control.lqr(aa, ba, q, r)
        disc = control.c2d(control.ss(aa, ba, np.eye(3), np.zeros((3, 1))), config.time_step)
        kd, _, ed = control.dlqr(disc.A, disc.B, q, r)
        angles.append(float(op.states[0]))
        gains.append(np.asarray(kd).reshape(-1))
        continuous.append(np.asarray(kc).reshape(-1))
        poles.append(np.asarray(ed))
    return {"angles": np.array(angles), "gains": np.array(gains), "continuous_gains": np.array(continuous),
            "poles": poles}  # fmt: skip


@register(ENV)
class RetractionLQR(RetractionController):
    """Gain-scheduled discrete LQR with integral action on the force error.

    What: ``x = x_ff − k_ω(θ)·(θ̇ − θ̇_ref(θ)) − k_P(θ)·(P_L − P_ref) − k_z(θ)·z``, ``z = ∫(F − F_ref) dt``,
    with ``θ̇_ref = ẏ_ref/(−ℓ'(θ))`` and ``P_ref = (F_ref + B·ẏ_ref)/c_y`` the operating point of the
    measured reference at the design speed, ``x_ff`` the feed-forward of the module docs.  How
    (:func:`lqr_schedule`): ``linearize`` at :data:`SCHEDULE` points of the design-speed retraction,
    ``dlqr`` on the ``c2d`` model at 10 ms with Bryson weights :data:`LQR_WEIGHTS` (30 N of force
    error, 0.03 m/s of speed, 30 N·s of integral, a full input), the gains interpolated linearly on
    the measured angle.  Nominal gains over the path: ``k_ω`` −2.0 to −4.0 /(rad/s) (positive speed
    feedback: it unloads the force loop of the inertia), ``k_P`` 4.0–4.3e-7 /Pa (4.2e-4 /N of
    pressure force), ``k_z`` 4.9–5.0e-4 /(N·s); closed-loop discrete poles at most 0.9975
    (``lqr_schedule(...)["poles"]``).  The continuous ``lqr`` gains (``"continuous_gains"``,
    mid-stroke ``k_P`` 3.2e-5 /Pa) are two orders larger: without the sample-and-hold the optimum
    takes a bandwidth 10 ms cannot give.  The integrator is preloaded with minus
    the start's momentum and frozen while the valve saturates (as the PID's).  The weights were
    picked from a small grid on the nominal retraction (the lowest force RMS error that still stows
    within the nominal time).
    """

    name = "lqr"

    def __init__(self, config: RetractionConfig, scales: dict | None = None, weights: dict | None = None,
                 time_fraction=None):  # fmt: skip
        super().__init__(config, scales, time_fraction)
        w = dict(LQR_WEIGHTS, **(weights or {}))
        schedule = lqr_schedule(config, self.time_fraction, (w["force"], w["speed"], w["integral"], w["input"]))
        self.angles, self.gains = schedule["angles"], schedule["gains"]

    def _reset_state(self, n):
        self._s_integral = np.full(n, -self.momentum)

    def references(self, x: dict):
        """``(ẏ_ref, F_ref)``: the stroke speed (m/s) and the force (N) the law follows at the decoded
        observation ``x``: the design speed and the measured path."""
        return self.speed, x["reference"]

    def gains_at(self, x: dict):
        """``(k_ω, k_P, k_z)`` at the decoded observation ``x``: the schedule interpolated on the measured angle."""
        return tuple(np.interp(x["angle"], self.angles, self.gains[:, j]) for j in range(3))

    def _act(self, obs):
        x = self.decode(obs)
        theta = x["angle"]
        speed, reference = self.references(x)
        k_rate, k_pressure, k_int = self.gains_at(x)
        omega_ref = speed / (-self.lever(theta))
        pressure_ref = (reference + self.damping * speed) / self.cy
        e = x["force"] - reference
        u = (
            self.feed_forward(reference, speed)
            - k_rate * (x["angle_rate"] - omega_ref)
            - k_pressure * (x["pressure"] - pressure_ref)
            - k_int * self._s_integral
        )
        free = ~(((u >= 1.0) & (e < 0.0)) | ((u <= -1.0) & (e > 0.0)))
        self._s_integral = self._s_integral + np.where(free, e * self.dt, 0.0)
        return u[:, None]


# End-of-stroke cushion (Retraction-v1) -----------------------------------------------------------------

#: The cushioned arrival's impact on the hook may reach this fraction of its design limit: the rest is the margin
#: for the randomized plants (load factor, supply, friction) and the speed error of the loop at the hook.
ARRIVAL_MARGIN = 0.5
#: The cushion's deceleration ``a`` takes this fraction of ``F₀`` out of the path's force at the up-lock's
#: effective mass (the reward's tracking band, :data:`gear_env.envs.retraction.TRACKING_BAND`).
CUSHION_FORCE_FRACTION = 0.1
#: Bryson weights of the cushion's LQR schedule (as :data:`LQR_WEIGHTS`): 3 mm/s of speed against 300 N of force
#: error, so that the law follows the cushion's speed (a speed feedback of the stabilizing sign) where the
#: nominal schedule, built to follow force, feeds the speed back positively and would stall the slowed leg.
CUSHION_WEIGHTS = {"force": 300.0, "speed": 0.003, "integral": 300.0, "input": 1.0}


def latched_model(config: RetractionConfig):
    """The leg held by the up-lock hook, as a python-control ``nlsys`` around the core's derivative kernel.

    As :func:`design_model` with the hook closed (``lock_time`` > 0): states ``theta, omega, P``, input ``x``,
    outputs ``tau_lock`` (the hook's torque, N·m) and ``F`` (N).  ``config.geometry.latch`` must be on.
    """
    if not config.geometry.latch:
        raise ValueError("latched_model needs a config with geometry.latch=True")

    def output(full, params, u):
        force, _, _ = rt.actuator_force(full, params, u)
        return np.array([rt.lock_torque(full, params), force])

    return _leg_model(config, output, ["tau_lock", "F"], "latched", lock_time=1.0)


def _inverse_dynamics(config: RetractionConfig, theta, omega, alpha):
    """The piston force (N) that gives the leg the acceleration ``alpha`` at ``(theta, omega)``, unlatched.

    From the core's kernel in force-input mode (its ``θ̈`` is affine in the force): two evaluations, no
    second copy of the equations.
    """
    params = rt.pack_retraction(config, force_input=True)
    state = np.zeros((len(theta), len(rt.RETRACTION_STATE)))
    state[:, rt.THETA], state[:, rt.OMEGA] = theta, omega
    out = np.empty_like(state)
    accelerations = []
    for force in (0.0, 1.0e4):
        rt.retraction_derivatives(state, params, np.full((len(theta), 1), force), out)
        accelerations.append(out[:, rt.OMEGA].copy())
    slope = (accelerations[1] - accelerations[0]) / 1.0e4
    return (alpha - accelerations[0]) / slope


@functools.lru_cache(maxsize=16)
def cushion_design(config: RetractionConfig, hook: RetractionConfig, time_fraction: float) -> dict:
    """The end-of-stroke cushion of :class:`RetractionCushionLQR`: how slowly to arrive, and the path there.

    1. The hook's impact gain (python-control): ``find_operating_point`` of :func:`latched_model` on ``hook``
       (the in-service nominal: the leg at ``θ_up`` held by the hook and the actuator at the path's final
       force), ``linearize`` there, and ``initial_response`` from a unit arrival rate (``θ̇ = 1 rad/s``, the hook
       undeflected): ``G = max |τ_lock|`` (N·m per rad/s; the damper's step and the spring's swing).
    2. The arrival rate ``ω_a = ARRIVAL_MARGIN·τ_lim/G`` (``τ_lim`` the hook's design limit,
       :func:`gear_env.physics.retraction.lock_torque_limit`), stroke speed ``v_a = ω_a·|ℓ'(θ_up)|``.
    3. The deceleration ``a = CUSHION_FORCE_FRACTION·F₀/M_eff`` with ``M_eff = I/ℓ'² + M_a`` at the up-lock
       (its inertial force is the tracking band's 10 % of ``F₀``; the slower leg also needs less of the path's
       force to turn, as the shrinking lever speeds a constant stroke speed up: ``ΔF`` reaches −2.3 kN at the
       hook), so the stroke speed ``v(y) = min(v_d, √(v_a² + 2·a·(y_up − y)))`` (``v_d`` the design speed) over
       a cushion of ``(v_d² − v_a²)/(2a)``.
    4. The force change along it, ``ΔF(y) = F(v(y)) − F(v_d)``: the inverse dynamics of ``config`` (the
       nominal the other laws are designed on) from the core's kernel (:func:`_inverse_dynamics`).

    Returns ``{"gain", "limit", "arrival_rate", "arrival_speed", "deceleration", "length", "stroke", "speed",
    "force_change", "operating_point"}`` (SI).
    """
    import control

    scales = spec(ENV).observation_scales(config)
    full_stroke = scales["stroke"]
    design_speed = full_stroke / (time_fraction * config.nominal_time)
    # 1. The hook's impact gain on the latched in-service model.
    up = hook.geometry.up_lock_angle
    sys = latched_model(hook)
    a = hook.actuator
    end_force = float(rt.reference_path(hook)[1][-1])
    pressure = end_force / a.piston_area
    guess = (a.flow_pressure_coefficient + a.leakage_coefficient) * pressure / a.flow_gain
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        op = control.find_operating_point(
            sys, [up, 0.0, pressure], [guess], ix=[1, 2], derivs=[0.0, 0.0, 0.0], idx=[1, 2]
        )
    lin = control.linearize(sys, op.states, op.inputs)
    response = control.initial_response(lin, np.linspace(0.0, 0.2, 4001), [0.0, 1.0, 0.0])
    gain = float(np.abs(response.outputs[0]).max())
    limit = rt.lock_torque_limit(hook)
    arrival_rate = ARRIVAL_MARGIN * limit / gain
    params = rt.pack_retraction(config)
    _, lever, _ = rt.linkage(config.geometry.up_lock_angle, params)
    arrival_speed = arrival_rate * abs(float(lever))
    # 3. The deceleration and the speed profile.
    mass = params[rt.LEG_INERTIA] / float(lever) ** 2 + config.actuator.mass
    deceleration = CUSHION_FORCE_FRACTION * scales["force"] / mass
    length = max(0.0, (design_speed**2 - arrival_speed**2) / (2.0 * deceleration))
    stroke = np.linspace(0.0, full_stroke, 2001)
    speed = np.minimum(design_speed, np.sqrt(arrival_speed**2 + 2.0 * deceleration * (full_stroke - stroke)))
    slope = np.where(speed < design_speed, -deceleration / speed, 0.0)  # dv/dy
    # 4. The force change: inverse dynamics along the profile and along the design speed.
    theta = rt._angle_at_length(params[rt.REST_LENGTH] - stroke, params, config.geometry.up_lock_angle)
    _, rate, second = rt.linkage(theta, params)
    forces = []
    for v, dv in ((speed, slope), (np.full_like(stroke, design_speed), np.zeros_like(stroke))):
        omega = -v / rate
        alpha = -v * dv / rate - v**2 * second / rate**3
        forces.append(_inverse_dynamics(config, theta, omega, alpha) + config.actuator.mass * v * dv)
    return {
        "gain": gain,
        "limit": limit,
        "arrival_rate": arrival_rate,
        "arrival_speed": arrival_speed,
        "deceleration": deceleration,
        "length": length,
        "stroke": stroke,
        "speed": speed,
        "force_change": forces[0] - forces[1],
        "operating_point": op,
    }


@register(ENV)
class RetractionCushionLQR(RetractionLQR):
    """:class:`RetractionLQR` with an end-of-stroke cushion in its references: the leg arrives at the hook slowly.

    What: the same scheduled LQR law, following instead of the design speed the cushioned stroke speed
    ``v(y)`` and instead of the path the path plus the force change of that deceleration, ``F_ref(y) + ΔF(y)``
    (:func:`cushion_design`); once the leg is at the up-lock it holds (speed reference 0).  Why: on the
    in-service gear the hook latches, and an arrival at the design speed (0.5 rad/s at the lock) loads it to
    1.7 times its design limit; the lock load grows with the arrival rate (``G`` N·m per rad/s).  How:
    python-control measures ``G`` on the latched in-service model (``initial_response`` of its
    linearization), the arrival rate takes :data:`ARRIVAL_MARGIN` of the limit, the deceleration's inertial
    force is the tracking band; in the cushion the gains are a second ``dlqr`` schedule weighted on speed
    (:data:`CUSHION_WEIGHTS`: the nominal schedule's positive speed feedback stalls a leg slowed below its
    reference, 0.4 mm short of the hook), and at the hook the nominal law holds it.  Nominal: ``G`` = 1.81e4
    N·m per rad/s, arrival 0.164 rad/s (16.7 mm/s of stroke), an 18.5 mm cushion decelerating at 0.098 m/s²
    (``cushion_design(...)``); cushion gains ``k_ω`` +4.1 /(rad/s) against the nominal −2.0 at the up-lock.
    On the in-service nominal it loads the hook to 2.96 kN·m (0.50 of the limit) where the LQR reaches
    10.3 kN·m, arriving at 6.90 s; the price is the path's force in the last 19 mm (force RMS error 375 N
    against 181 N).  Designed on the nominal config (the path, the gains) and the hook's nominal data
    (``hook``, default :data:`gear_env.presets.F15_RETRACTION_IN_SERVICE`).

    Args:
        config, scales, weights, time_fraction: as :class:`RetractionLQR`.
        hook: a config with the latch whose hook (stiffness, damping, design limit) the cushion is sized for.
    """

    name = "lqr_cushion"

    def __init__(self, config: RetractionConfig, scales: dict | None = None, weights: dict | None = None,
                 time_fraction=None, hook: RetractionConfig | None = None):  # fmt: skip
        super().__init__(config, scales, weights, time_fraction)
        from gear_env import presets

        self.hook = presets.F15_RETRACTION_IN_SERVICE if hook is None else hook
        self.cushion = cushion_design(config, self.hook, self.time_fraction)
        self.up_lock_angle = config.geometry.up_lock_angle
        self.cushion_start = self.cushion["stroke"][-1] - self.cushion["length"]
        w = CUSHION_WEIGHTS
        schedule = lqr_schedule(config, self.time_fraction, (w["force"], w["speed"], w["integral"], w["input"]))
        self.cushion_gains = schedule["gains"]

    def gains_at(self, x: dict):
        """The speed-weighted schedule (:data:`CUSHION_WEIGHTS`) in the cushion, the nominal one elsewhere (the
        latched leg is a stiffer plant, on which the speed-weighted gains ring)."""
        nominal = super().gains_at(x)
        inside = self.in_cushion(x)
        return tuple(
            np.where(inside, np.interp(x["angle"], self.angles, self.cushion_gains[:, j]), nominal[j]) for j in range(3)
        )

    def in_cushion(self, x: dict) -> np.ndarray:
        """Whether the leg is in the cushion: past its start, short of the up-lock (bool per member)."""
        return (x["stroke"] >= self.cushion_start) & (x["angle"] < self.up_lock_angle)

    def references(self, x: dict):
        """In the cushion its speed and the path plus the deceleration's force change; elsewhere the LQR's."""
        c = self.cushion
        inside = self.in_cushion(x)
        speed = np.where(inside, np.interp(x["stroke"], c["stroke"], c["speed"]), self.speed)
        change = np.where(inside, np.interp(x["stroke"], c["stroke"], c["force_change"]), 0.0)
        return speed, x["reference"] + change
