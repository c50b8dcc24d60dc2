"""Classical controllers of the stand-alone servo-hydraulic actuator (:mod:`gear_env.envs.actuator`).

The same two laws as the retraction's (:mod:`baselines.retraction`), here on the displacement:
a PID on the tracking error ``e = y_ref − y`` and a discrete LQR with integral action, both with a
model feed-forward from the reference preview.  Each is designed with python-control on one of the
two models of MODEL.md section 5 (the nominal :class:`gear_env.params.ActuatorTestConfig` only):

* the **simple** model ``ẏ = (c_x/c_y)·x``: an integrator, ``G(s) = v₀/s``;
* the **compressible** model: ``control.linearize`` of a ``control.nlsys`` around the core's
  :func:`gear_env.physics.actuator.actuator_derivatives` (exact: the model is linear below the
  relief pressure), ``G(s) = c_x·c_y / ((V/K_B·s + c_p + L)(M s² + B s + K) + c_y² s)``, a hydraulic
  mode at 0.84 rad/s with ζ 0.08 and the leak-back pole (40 s).

Registered (``CONTROLLERS["Actuator"]``): ``pid`` and ``lqr`` designed on the environment's own
model (``config.actuator.model``; the turbulent valve is designed on its compressible
linearization), ``pid_simple_design`` and ``lqr_simple_design`` designed on the simple model
whatever the plant.  Where the simple-model designs fail: their crossover (2 rad/s, chosen for the
integrator) sits above the compressible plant's lightly damped 0.84 rad/s mode, so on the
compressible plant the loop is unstable (closed-loop pole |z| 1.011) and ends in a limit cycle
bounded by the valve's saturation, overshooting to 0.19 m with pressure swings of about 116 kPa (the
benchmark's Actuator targets give the RMS errors, ``docs/results/Actuator.md``); on the simple plant
they track as designed.

Feed-forward (all four): the reference's slope and curvature at the middle of the coming step
from a quadratic through the observation's reference and its 10- and 20-step previews;
``x_ff = ẏ_ref/v₀`` for the simple model (its exact inverse: the paper's half-sine input on the
paper's reference), and for the compressible one the quasi-static inverse
``x_ff = (c_y·ẏ_ref + (c_p + L)·P_ref)/c_x`` with ``P_ref = (K·y_ref + B·ẏ_ref + M·ÿ_ref)/c_y``
(the leakage that holds the load against its spring included).
"""

import functools
import math
import warnings
from dataclasses import replace

import numpy as np

from baselines.controller import Controller, register
from gear_env.params.actuator import ActuatorTestConfig
from gear_env.physics import actuator as ac
from gear_env.registry import spec

ENV = "Actuator"
# Observation columns.
_ERROR, _Y, _V, _P, _REF, _AHEAD10, _AHEAD20, _AHEAD40, _X, _TIME = range(10)

#: Design crossovers (rad/s): the simple model's loop, and the compressible one's (below its 0.84 rad/s mode).
SIMPLE_CROSSOVER = 2.0
COMPRESSIBLE_CROSSOVER = 0.3
#: The compressible PID's integral corner as a fraction of its crossover.
INTEGRAL_RATIO = 0.1


def observation_scales(config: ActuatorTestConfig, amplitude: float | None = None) -> dict:
    """Deprecated: the environment's calibration is :func:`gear_env.envs.actuator.observation_scales`
    (``gear_env.registry.spec("Actuator").observation_scales``); this alias goes in the next version."""
    warnings.warn(
        "baselines.actuator.observation_scales is deprecated; use gear_env.envs.actuator.observation_scales",
        DeprecationWarning,
        stacklevel=2,
    )
    return spec(ENV).observation_scales(config, amplitude=amplitude)


def design_model(config: ActuatorTestConfig):
    """The compressible actuator as a python-control ``nlsys`` around the core's derivative kernel.

    States ``y, ydot, P`` (m, m/s, Pa), input ``x``, output ``y``.
    """
    import control

    params = ac.pack_actuator(replace(config.actuator, model="compressible"))
    out = np.zeros(3)

    def update(t, x, u, p):
        ac.actuator_derivatives(np.asarray(x, dtype=float), params, np.asarray(u, dtype=float), out)
        return out.copy()

    return control.nlsys(
        update, lambda t, x, u, p: x[:1], states=["y", "ydot", "P"], inputs=["x"], outputs=["y"], name="actuator"
    )


@functools.lru_cache(maxsize=32)
def linear_model(config: ActuatorTestConfig, model: str):
    """``(A, B)`` of the design model: ``"simple"`` the integrator ``ẏ = v₀·x`` (state ``y``), else
    ``control.linearize`` of :func:`design_model` at rest (states ``y, ẏ, P``)."""
    import control

    if model == "simple":
        return np.array([[0.0]]), np.array([[config.actuator.velocity_gain]])
    lin = control.linearize(design_model(config), np.zeros(3), np.zeros(1))
    return np.asarray(lin.A), np.asarray(lin.B)


def _margins(loop, dt):
    import control

    gm, pm, sm, wpc, wgc, wms = control.stability_margins(loop)
    poles = control.poles(control.feedback(loop, 1))
    return {"gain_margin": float(gm), "phase_margin": float(pm), "crossover": float(wgc), "stability_margin":
            float(sm), "max_pole": float(np.abs(poles).max())}  # fmt: skip


@functools.lru_cache(maxsize=32)
def pid_design(config: ActuatorTestConfig, model: str) -> dict:
    """PID gains on ``model`` and the margins of the discrete loop on both models (python-control).

    The controller ``C(z) = K_p + K_i·Δt/(z − 1) + K_d·(1 − z⁻¹)/Δt`` at the test's step, the plant
    ``c2d`` (zero-order hold) of :func:`linear_model`.

    * simple: ``G = v₀/s``; ``K_p = ω_c/v₀`` puts the crossover at :data:`SIMPLE_CROSSOVER`,
      ``K_i = K_p·ω_c·`` :data:`INTEGRAL_RATIO`, no derivative (an integrator needs none).
    * compressible: the derivative (on the measured velocity, ``ė = ẏ_ref − ẏ``) is the velocity
      feedback whose inner loop brings the hydraulic mode's damping ratio closest to 0.7 over a log
      grid of ``K_d`` in 1–1e4 /(m/s); it lands on the grid's low end (1.0), so the derivative
      does little; ``K_p`` is then bisected for the crossover :data:`COMPRESSIBLE_CROSSOVER`
      (below the 0.84 rad/s mode) and ``K_i = K_p·ω_c·`` :data:`INTEGRAL_RATIO`.  Nominal: ``K_p``
      10.3 /m, ``K_i`` 0.31 /(m·s), ``K_d`` 1.0 /(m/s); on the compressible plant PM 84° at
      0.26 rad/s but a gain margin of only 1.07 (the resonance peak) and a stability margin of 0.06.
    * simple, nominal: ``K_p`` 78.7 /m, ``K_i`` 15.7 /(m·s): PM 83° at 2.0 rad/s on the simple
      plant; on the compressible plant PM −80°, closed-loop pole |z| 1.011 (unstable).
    """
    import control

    dt = config.step
    z = control.tf([1.0, 0.0], [1.0], dt)
    plants = {}
    for m in ("simple", "compressible"):
        a, b = linear_model(config, m)
        plants[m] = control.c2d(control.ss2tf(control.ss(a, b, np.eye(len(a))[:1], 0.0)), dt, "zoh")
    v0 = config.actuator.velocity_gain
    if model == "simple":
        kp = SIMPLE_CROSSOVER / v0
        ki = kp * SIMPLE_CROSSOVER * INTEGRAL_RATIO
        kd = 0.0
    else:
        a, b = linear_model(config, "compressible")
        best = None
        for kd in np.geomspace(1.0, 1e4, 121):
            # The velocity loop alone: A − B·K_d·[0, 1, 0].
            closed = a - b @ np.array([[0.0, kd, 0.0]])
            eig = np.linalg.eigvals(closed)
            pair = eig[np.argmax(np.abs(eig.imag))]
            zeta = -pair.real / abs(pair) if abs(pair.imag) > 1e-9 else 1.0
            if best is None or abs(zeta - 0.7) < abs(best[1] - 0.7):
                best = (kd, zeta)
        kd = float(best[0])
        low, high = 1e-3, 1e5
        for _ in range(80):
            kp = math.sqrt(low * high)
            wc = _margins((kp + kd * (1.0 - z**-1) / dt) * plants["compressible"], dt)["crossover"]
            low, high = (low, kp) if not math.isfinite(wc) or wc > COMPRESSIBLE_CROSSOVER else (kp, high)
        kp = math.sqrt(low * high)
        ki = kp * COMPRESSIBLE_CROSSOVER * INTEGRAL_RATIO
    controller = kp + ki * dt / (z - 1.0) + kd * (1.0 - z**-1) / dt
    margins = {m: _margins(controller * plants[m], dt) for m in plants}
    return {"kp": kp, "ki": ki, "kd": kd, "margins": margins, "dt": dt}


#: Bryson weights of the LQR: position error (m), integral (m·s), input.
LQR_WEIGHTS = {"simple": (0.002, 0.002, 1.0), "compressible": (0.002, 0.005, 1.0)}


@functools.lru_cache(maxsize=32)
def lqr_design(config: ActuatorTestConfig, model: str) -> dict:
    """``dlqr`` gains on the ``c2d`` model with the integral of the error, and the continuous ``lqr``.

    States: ``(y − y_ref, z)`` (simple) or ``(y − y_ref, ẏ − ẏ_ref, P − P_ref, z)`` (compressible),
    ``z = ∫(y − y_ref) dt``; Bryson ``Q`` on the position error and the integral
    (:data:`LQR_WEIGHTS`), ``R`` on the input; the discrete gains are used online.
    """
    import control

    dt = config.step
    a, b = linear_model(config, model)
    n = len(a)
    aa = np.block([[a, np.zeros((n, 1))], [np.eye(n)[:1], np.zeros((1, 1))]])
    ba = np.vstack([b, [[0.0]]])
    y_tol, z_tol, u_tol = LQR_WEIGHTS[model]
    q = np.zeros((n + 1, n + 1))
    q[0, 0], q[n, n] = 1.0 / y_tol**2, 1.0 / z_tol**2
    r = np.array([[1.0 / u_tol**2]])
    kc, _, _ = control.lqr(aa, ba, q, r)
    disc = control.c2d(control.ss(aa, ba, np.eye(n + 1), np.zeros((n + 1, 1))), dt)
    kd, _, poles = control.dlqr(disc.A, disc.B, q, r)
    return {"gains": np.asarray(kd).reshape(-1), "continuous_gains": np.asarray(kc).reshape(-1), "poles": poles}


class ActuatorController(Controller):
    """Base: decodes the observation and computes the feed-forward of the design model.

    Args:
        config: the nominal test (its ``actuator.model`` is the plant's, and the design model of
            ``pid``/``lqr``).
        scales: the calibration (default :func:`gear_env.envs.actuator.observation_scales`).
        design: ``"simple"`` or ``"compressible"``; default from ``config.actuator.model``.
    """

    env_name = ENV
    obs_dim = 10
    design = None

    def __init__(self, config: ActuatorTestConfig, scales: dict | None = None, design: str | None = None):
        super().__init__(config, scales)
        model = design or self.design or config.actuator.model
        self.model = "simple" if model == "simple" else "compressible"
        a = config.actuator
        self.v0 = a.velocity_gain
        self.cx, self.cy = a.flow_gain, a.piston_area
        self.cpl = a.flow_pressure_coefficient + a.leakage_coefficient
        self.mass, self.damping, self.stiffness, self.load = a.mass, a.damping, a.load_stiffness, a.load_force
        self.dt = config.step

    def reference(self, obs):
        """``(y_ref, ẏ_ref, ÿ_ref)`` at the middle of the coming step, from the preview's quadratic."""
        a0 = self.scales["amplitude"]
        r0, r10, r20 = obs[:, _REF] * a0, obs[:, _AHEAD10] * a0, obs[:, _AHEAD20] * a0
        curve = (r20 - 2.0 * r10 + r0) / 200.0  # per step²
        slope = (r10 - r0) / 10.0 - 10.0 * curve
        s = 0.5
        return r0 + slope * s + curve * s**2, (slope + 2.0 * curve * s) / self.dt, 2.0 * curve / self.dt**2

    def feed_forward(self, y_ref, v_ref, a_ref):
        if self.model == "simple":
            return v_ref / self.v0, np.zeros_like(y_ref)
        pressure = (self.stiffness * y_ref + self.damping * v_ref + self.mass * a_ref + self.load) / self.cy
        return (self.cy * v_ref + self.cpl * pressure) / self.cx, pressure


class ActuatorPID(ActuatorController):
    """PID on the displacement error with the design model's feed-forward.

    ``x = x_ff + K_p·e + K_i·∫e dt + K_d·(ẏ_ref − ẏ)``, ``e = y_ref − y`` (measured); gains from
    :func:`pid_design` on the design model; the integral frozen while the valve saturates in the
    error's direction.
    """

    name = "pid"

    def __init__(self, config, scales=None, design=None):
        super().__init__(config, scales, design)
        gains = pid_design(config, self.model)
        self.kp, self.ki, self.kd = gains["kp"], gains["ki"], gains["kd"]

    def _reset_state(self, n):
        self._s_integral = np.zeros(n)

    def _act(self, obs):
        y_ref, v_ref, a_ref = self.reference(obs)
        ff, _ = self.feed_forward(y_ref, v_ref, a_ref)
        e = obs[:, _ERROR] * self.scales["amplitude"]
        velocity = obs[:, _V] * self.scales["velocity"]
        u = ff + self.kp * e + self.ki * self._s_integral + self.kd * (v_ref - velocity)
        free = ~(((u >= 1.0) & (e > 0.0)) | ((u <= -1.0) & (e < 0.0)))
        self._s_integral = self._s_integral + np.where(free, e * self.dt, 0.0)
        return u[:, None]


class ActuatorLQR(ActuatorController):
    """Discrete LQR with integral action on the displacement error, with the feed-forward.

    ``x = x_ff − K·(y − y_ref, [ẏ − ẏ_ref, P_L − P_ref,] z)``, ``z = ∫(y − y_ref) dt``; ``K`` from
    :func:`lqr_design` on the design model; the integral frozen while the valve saturates.
    """

    name = "lqr"

    def __init__(self, config, scales=None, design=None):
        super().__init__(config, scales, design)
        self.gains = lqr_design(config, self.model)["gains"]

    def _reset_state(self, n):
        self._s_integral = np.zeros(n)

    def _act(self, obs):
        y_ref, v_ref, a_ref = self.reference(obs)
        ff, p_ref = self.feed_forward(y_ref, v_ref, a_ref)
        sc = self.scales
        e = -obs[:, _ERROR] * sc["amplitude"]  # y − y_ref
        k = self.gains
        u = ff - k[0] * e - k[-1] * self._s_integral
        if self.model == "compressible":
            u = u - k[1] * (obs[:, _V] * sc["velocity"] - v_ref) - k[2] * (obs[:, _P] * sc["pressure"] - p_ref)
        free = ~(((u >= 1.0) & (e < 0.0)) | ((u <= -1.0) & (e > 0.0)))
        self._s_integral = self._s_integral + np.where(free, e * self.dt, 0.0)
        return u[:, None]


register(ENV, "pid")(ActuatorPID)
register(ENV, "lqr")(ActuatorLQR)


@register(ENV)
class ActuatorPIDSimpleDesign(ActuatorPID):
    """:class:`ActuatorPID` designed on the simple model whatever the plant (the paper's question)."""

    name = "pid_simple_design"
    design = "simple"


@register(ENV)
class ActuatorLQRSimpleDesign(ActuatorLQR):
    """:class:`ActuatorLQR` designed on the simple model whatever the plant."""

    name = "lqr_simple_design"
    design = "simple"
