"""Classical controllers of the semi-active drop test (:mod:`gear_env.envs.drop_test`).

Each controller is designed on the **nominal** model only: the
:class:`gear_env.params.DropTestConfig` the environment is built with (for the
Monte-Carlo suite the nominal 10 ft/s drop, not the randomized plants) and the
observation's fixed calibration (:func:`gear_env.envs.drop_test.observation_scales`).
What they measure is the observation: stroke, stroke rate, gas pressure, strut
and ground force, the valve's area, the sprung mass's load factor.

* ``passive``: the best fixed orifice (scipy ``minimize_scalar`` on the nominal drop).
* ``metering_pin``: orifice area a monotone piecewise-linear function of stroke, knots optimized (scipy).
* ``force_tracking``: model inversion of the orifice law to a flat, energy-based force target,
  with wheel-hop damping, valve-lag prediction and a PI correction.
* ``skyhook``: semi-active skyhook damping of the sprung mass, gain from the python-control
  linearization, scaled by a one-parameter optimization.
* ``lqr``: clipped-optimal discrete LQR (python-control ``nlsys`` / ``find_operating_point`` / ``linearize`` /
  ``c2d`` / ``dlqr``, the valve lag a state, a weight on the command's rate) about the flat-force operating point.
* ``force_tracking_kalman``, ``lqr_kalman``: those two laws on the estimates of a Kalman filter designed for the
  in-service sensors (:mod:`baselines.drop_estimation`: python-control ``c2d`` / ``dlqe``, the one-step delay
  predicted, the contact switched), for ``DropTest-v1``'s noisy, biased, late readings.
* ``force_tracking_adaptive``: ``force_tracking_kalman`` with the gas charge fitted at touchdown.

Every semi-active law ends in the same place: a desired strut force, clipped to
what the orifice can make at the current stroke rate (a semi-active damper only
dissipates), turned into an area by inverting ``F_hyd = ρ·A_h³/(2·C_d²·A_o²)·ṡ|ṡ|``
with the predicted stroke rate, and led through the valve's first-order lag.
"""

import functools
import math
import warnings

import numpy as np

from baselines.controller import Controller, register
from baselines.drop_estimation import (
    MEASURED,
    STATES,
    charge_estimate,
    charge_update,
    estimator_design,
    in_contact,
    initial_estimate,
    kalman_step,
    polytrope_shape,
)
from gear_env import units
from gear_env.envs.drop_test import IN_SERVICE_SENSORS
from gear_env.metrics import ideal_peak_force
from gear_env.params.drop import DropTestConfig
from gear_env.physics import drop as dp
from gear_env.physics import strut as st

ENV = "DropTest"
G = units.STANDARD_GRAVITY
# Observation columns.
_S, _SD, _P, _FS, _FG, _AREA, _N, _PEAK = range(8)


class DropTestController(Controller):
    """Base of the drop-test controllers: decodes the observation to SI and maps areas to actions.

    Args:
        config: the nominal drop test.
        scales: the observation calibration, :func:`gear_env.envs.drop_test.observation_scales`
            of the environment (default: that of ``config`` without randomization).
    """

    env_name = ENV
    obs_dim = 8

    def __init__(self, config: DropTestConfig, scales: dict | None = None):
        super().__init__(config, scales)
        strut, drop = config.strut, config.drop
        self.area_min, self.area_max = strut.orifice_area_min, strut.orifice_area_max
        self.dt = config.time_step
        self.tau = strut.valve_time_constant
        # Fraction of a commanded change the valve makes within one step.
        self.alpha = 1.0 - math.exp(-self.dt / self.tau) if self.tau > 0.0 else 1.0
        self.coefficient_unit = strut.oil_density * strut.hydraulic_area**3 / (2.0 * strut.discharge_coefficient**2)
        self.piston_area = strut.piston_area
        self.max_stroke = strut.max_stroke
        self.sprung_mass, self.unsprung_mass = drop.sprung_mass, drop.unsprung_mass
        self.tire_stiffness = config.tire.stiffness
        self.mu, self.cutoff = strut.friction_coefficient, strut.friction_cutoff_speed
        self.gas_preload_pressure, self.gas_volume = strut.extended_pressure, strut.extended_volume
        self.polytropic_exponent = strut.polytropic_exponent

    # Decoding --------------------------------------------------------------------------------------

    def decode(self, obs: np.ndarray) -> dict:
        """The observation batch in SI: stroke, stroke_rate, gas_force, strut_force, ground_force, area, load_factor."""
        sc = self.scales
        lo, hi = self.area_min, self.area_max
        return {
            "stroke": obs[:, _S] * sc["stroke"],
            "stroke_rate": obs[:, _SD] * sc["stroke_rate"],
            "gas_force": obs[:, _P] * sc["gas_pressure"] * self.piston_area,
            "strut_force": obs[:, _FS] * sc["force"],
            "ground_force": obs[:, _FG] * sc["force"],
            "area": lo + 0.5 * (obs[:, _AREA] + 1.0) * (hi - lo),
            "load_factor": obs[:, _N],
        }

    def action(self, area: np.ndarray) -> np.ndarray:
        """Actions of commanded areas (m²), clipped to the valve's range."""
        area = np.clip(area, self.area_min, self.area_max)
        return (2.0 * (area - self.area_min) / (self.area_max - self.area_min) - 1.0)[:, None]

    # Orifice law -----------------------------------------------------------------------------------

    def hydraulic_force(self, area, rate):
        """``F_hyd`` of the orifice law (N)."""
        return self.coefficient_unit / area**2 * rate * np.abs(rate)

    def area_for(self, force, rate):
        """Area making hydraulic force ``force`` at stroke rate ``rate``: the inverse of the orifice law.

        Where the force cannot be made by dissipation (opposite sign to the rate, or zero), the
        largest area; where the rate is (nearly) zero, the smallest (ready for the coming stroke).
        """
        q = rate * np.abs(rate)
        with np.errstate(divide="ignore", invalid="ignore"):
            area = np.sqrt(self.coefficient_unit * q / force)
        area = np.where(force * q > 0.0, area, self.area_max)
        area = np.where(np.abs(rate) < 1e-4, self.area_min, area)
        return np.clip(np.nan_to_num(area, nan=self.area_max), self.area_min, self.area_max)

    def lead(self, target, area_now):
        """Command that brings the lagged valve from ``area_now`` to ``target`` at the end of the step."""
        return area_now + (target - area_now) / self.alpha


# Passive ---------------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def best_fixed_orifice(configs: tuple[DropTestConfig, ...]) -> float:
    """The fixed orifice area (m²) with the smallest mean peak ground force over ``configs``, bottoming penalized.

    ``scipy.optimize.minimize_scalar`` (bounded, on ``log A``) over the valve's range, each
    evaluation one batch of :func:`gear_env.simulate.drop_tests`.  Memoized per scenario set.
    """
    from scipy.optimize import minimize_scalar

    from gear_env.simulate import drop_tests

    configs = list(configs)

    def cost(log_area):
        runs = drop_tests(configs, float(np.exp(log_area)))
        return float(np.mean([_design_cost(r.metrics) for r in runs]))

    lo, hi = configs[0].strut.orifice_area_min, configs[0].strut.orifice_area_max
    result = minimize_scalar(cost, bounds=(math.log(lo), math.log(hi)), method="bounded", options={"xatol": 1e-4})
    return float(np.exp(result.x))


def _design_cost(m: dict) -> float:
    """What the designs minimize: peak ground force in weights, plus 1 W for bottoming (the env's penalty)."""
    return m["peak_ground_force_W"] + (1.0 if m["bottomed"] else 0.0)


@register(ENV)
class Passive(DropTestController):
    """The best fixed orifice for the nominal drop, found by optimization (not hand-picked).

    What: a constant area command.  Why: the passive strut every semi-active law must beat.
    How: :func:`best_fixed_orifice` minimizes the peak ground force (plus a bottoming penalty)
    over ``log A`` with ``scipy.optimize.minimize_scalar``; memoized per scenario set.
    """

    name = "passive"

    def __init__(self, config: DropTestConfig, scales: dict | None = None, design_set=None):
        super().__init__(config, scales)
        self.area = best_fixed_orifice(tuple(design_set) if design_set else (config,))

    def _act(self, obs):
        return self.action(np.full(obs.shape[0], self.area))


# Force tracking --------------------------------------------------------------------------------------------


def _read_only(array: np.ndarray) -> np.ndarray:
    view = array.view()
    view.flags.writeable = False
    return view


@register(ENV)
class ForceTracking(DropTestController):
    """Model-based force tracking: the orifice opened so that the ground force stays flat at the level that just
    stops the aircraft in the stroke left.

    What, each step (1 ms):

    1. Estimate: the wheel's deflection and speed from the tire load cell (``δ = F_g/k_t``,
       ``δ̇`` from its difference, corrected to the step's end with the wheel's acceleration
       ``(m·g + F_strut − F_g)/m``), the sprung speed ``v₁ = ṡ + δ̇``, the lift from the
       accelerometer before contact (``n = λ`` in free fall), the sprung mass from
       ``n·M·g = L + F_strut`` once the strut carries load.
    2. Target (the ideal constant-force stroke, recomputed online): the flat strut force that
       stops the sprung mass in the stroke left (to ``(1 − margin)·s_max``) plus the extra tire
       deflection, ``F = (M·g − L) + ½·M·v₁²/d``; the ground target is ``F + m·g``.  In a
       low-energy drop the stroke is shortened to where the gas spring alone holds that force
       (:meth:`flat_force_stroke`), so the stroke does not end on the rising gas spring.
    3. Wheel ringing: a flat strut force alone leaves the 16 Hz wheel mode undamped and the ground
       force overshoots.  The strut-force command instead places the wheel: it asks for the wheel
       acceleration ``−ω²·(δ − δ*) − 2ζω·δ̇`` toward ``δ* = F_g*/k_t``, i.e.
       ``F_strut* = F_g − m·g + m·a*``, which brings the ground force up to the target critically
       damped and holds it there.
    4. PI correction on the strut-force error (measured minus last step's command), for the model
       mismatch the inversion does not see.
    5. Inversion: clip ``F_strut*`` to what the orifice can make (semi-active: gas + friction +
       ``F_hyd`` between the largest and smallest area), subtract the measured gas force and the
       friction estimate, invert the orifice law at the stroke rate **predicted** at the end of
       the step, and lead the command through the valve lag (``τ = 2 ms``).

    After the first compression (stroke rate negative) it damps the rebound toward the static load.

    Gains: ``ω = 200 rad/s`` (about twice the wheel-hop frequency) and ``ζ = 0.7`` were chosen by a
    grid on the **nominal** drop only (ω 40–200, ζ 0.7–1.5: the smallest peak ground force that does
    not bottom).  The stroke ``margin = 5 %`` is a reserve: the nominal drop stays clear of the stop
    down to a 3.6 % margin (peak 2.369 W, against 2.386 W at 5 %), so 5 % keeps 1.4 % of the stroke
    for what the design model does not see (measured on the Monte-Carlo suite: 3.5 % of the drops
    bottom at 5 %, 7.7 % at 4 %); ``margin_slope`` (0, off) would schedule it (:meth:`stroke_margin`).
    The PI gains are small (``K_p = 0.2``,
    ``K_i = 20 /s``) so that the correction is far slower than the inversion and only removes bias,
    with anti-windup (it sees only forces the orifice could make).

    **In service** (``DropTest-v1``: noisy, biased, one-step-late sensors, MODEL.md 8.6), designed as above on the
    laboratory drop, the law's assumption of exact signals breaks: the sprung speed ``v₁ = ṡ + δ̇`` of its
    energy term and the stroke rate its orifice inversion divides by come from the stroke-rate channel, whose
    noise (σ = 0.01·v₀, about 0.04 m/s) it takes at face value.  Measured on the in-service FAR 25 reserve drop,
    mean of 16 sensor draws, every in-service effect of the plant on: with the stroke-rate noise alone (every
    other channel ideal) 2.275 W and 44 % of the draws bottom; with every channel's noise 2.349 W, 44 %; with
    the biases alone 1.893 W, none; with ideal sensors 1.818 W, the v0 figure.  The plant's physics costs it
    little; the stroke-rate noise costs it the stroke (the benchmark's
    ``in_service_*`` rows give the suite figures).  Mostly through the switch to the rebound law: one reading
    above 0.05 m/s then one below 0 ends the first compression, and before touchdown the noise alone does
    that (on ``in_service_nominal`` at step 7, the stroke's first maximum being at step 156; on the first 64
    drops of ``in_service_monte_carlo``, early in 55, and 43 of the 44 that bottom among them).  The valve
    then opens toward the static load and the strut strokes to its stop.  The switch is the laboratory
    design's, kept as it is: it is what the benchmark measures of a law that trusts exact signals (a switch
    armed only after 5 % of the stroke gave 2.02 W and 4.7 % bottoming on those 64 drops, measured, not
    shipped).  ``lqr`` shares the estimator, the switch and the cost;
    :class:`ForceTrackingKalman` is this law on the estimates of a filter designed for those sensors.
    """

    name = "force_tracking"
    omega = 200.0
    zeta = 0.7
    margin = 0.05
    margin_slope = 0.0
    kp = 0.2
    ki = 20.0
    lead_gain = 1.0

    def __init__(self, config: DropTestConfig, scales: dict | None = None, **gains):
        super().__init__(config, scales)
        for key, value in gains.items():
            if not hasattr(type(self), key):
                raise TypeError(f"unknown gain {key!r}")
            setattr(self, key, float(value))

    def _reset_state(self, n):
        self._s_prev_ground = np.zeros(n)
        self._s_contact = np.zeros(n, dtype=bool)
        self._s_lift = np.full(n, np.nan)
        self._s_mass = np.full(n, self.sprung_mass)
        self._s_flat_force = np.zeros(n)
        self._s_command = np.full(n, np.nan)
        self._s_integral = np.zeros(n)
        self._s_compressed = np.zeros(n, dtype=bool)
        self._s_rising = np.zeros(n, dtype=bool)

    @property
    def lift_estimate(self) -> np.ndarray:
        """The lift ratio ``L/W`` estimated from the accelerometer before contact, per environment (read-only;
        NaN until the first step)."""
        return _read_only(self._s_lift)

    @property
    def mass_estimate(self) -> np.ndarray:
        """The sprung mass estimated from the strut load (kg), per environment (read-only)."""
        return _read_only(self._s_mass)

    @property
    def flat_force_target(self) -> np.ndarray:
        """The flat force target of the last step (N, :meth:`flat_force`), per environment (read-only); residual
        agents observe it (:func:`agents.residual.base_features`)."""
        return _read_only(self._s_flat_force)

    def estimates(self, x):
        """Update the estimators; returns ``(δ, δ̇, v₁, a₂, lift force, sprung mass)`` at the step's end."""
        m = self.unsprung_mass
        ground, strut = x["ground_force"], x["strut_force"]
        contact = self.in_contact(x)
        first = contact & ~self._s_contact
        # Lift from the accelerometer before contact (free fall: n = L/W exactly).
        unknown = np.isnan(self._s_lift)
        self._s_lift = np.where(unknown & ~contact, x["load_factor"], self._s_lift)
        self._s_lift = np.where(np.isnan(self._s_lift), 0.0, self._s_lift)
        lift_ratio = self._s_lift
        mass = self._s_mass
        weight = (mass + m) * G
        lift = lift_ratio * weight
        # Sprung mass from n·M·g = L + F_strut, once the strut carries a clear load.
        loaded = contact & (strut > 0.8 * self.scales["force"]) & (x["load_factor"] > lift_ratio + 0.3)
        with np.errstate(divide="ignore", invalid="ignore"):
            estimate = (strut + lift_ratio * m * G) / ((x["load_factor"] - lift_ratio) * G)
        self._s_mass = np.where(loaded, 0.9 * mass + 0.1 * np.clip(estimate, 0.5 * mass, 2.0 * mass), mass)
        a2 = G + (strut - ground) / m
        delta, rate = self.tire_motion(x, contact, first, a2)
        self._s_contact |= contact
        v1 = x["stroke_rate"] + rate
        return delta, rate, v1, a2, lift, self._s_mass

    def in_contact(self, x):
        """Whether the tire carries load: a positive ground force."""
        return x["ground_force"] > 0.0

    def tire_motion(self, x, contact, first, a2):
        """The tire's deflection ``δ = F_g/k_t`` and rate ``δ̇`` at the step's end: the load cell's difference,
        corrected with the wheel's acceleration ``a₂`` (0 out of contact; from zero load at ``first`` contact)."""
        k, ground = self.tire_stiffness, x["ground_force"]
        delta = ground / k
        rate = (ground - self._s_prev_ground) / (k * self.dt) + 0.5 * self.dt * a2
        rate = np.where(first, ground / (k * self.dt) + 0.5 * self.dt * a2, rate)
        rate = np.where(contact, rate, 0.0)
        self._s_prev_ground = ground.copy()
        return delta, rate

    def flat_force(self, x, v1, delta_rate, lift, mass):
        """The flat ground force that stops the aircraft in the stroke left (N): the energy's flat force
        (:meth:`energy_flat_force`) over :meth:`flat_force_stroke`.  Kept as :attr:`flat_force_target`:
        residual agents observe it (:func:`agents.residual.base_features`)."""
        left = self.flat_force_stroke(x, v1, delta_rate, lift, mass)
        self._s_flat_force = self.energy_flat_force(x, v1, delta_rate, lift, mass, left)
        return self._s_flat_force

    def flat_force_stroke(self, x, v1, delta_rate, lift, mass):
        """The stroke the flat force is spread over, from the present stroke on (m).

        The stroke left to ``(1 − margin)·s_max``, or less where the gas spring would end the stroke
        first.  At the end of the stroke the orifice makes no force (``ṡ = 0``) and the strut holds the
        gas force alone, so a flat ground force ``F`` over a stroke ``ℓ`` is only reachable if
        ``F(ℓ) ≥ F_gas(s + ℓ) + m·g``.  In a low-energy drop (high lift) the flat force over the whole
        stroke is below the gas force at its end: aiming for it, the strut would run on into the rising
        gas spring and end above the flat force that stops it sooner.  ``ℓ`` is the largest stroke that
        meets the condition (a bisection to 0.01 mm: ``F(ℓ)`` falls and ``F_gas(s + ℓ)`` rises with
        ``ℓ``), with the gas force ahead carried from the measured one along the polytropic law, so that
        the preload need not be known.
        """
        stroke = x["stroke"]
        full = np.maximum((1.0 - self.stroke_margin()) * self.max_stroke - stroke, 1e-3)
        # The nominal gas law's ratio carries the measured force along (the preload cancels).
        gas = functools.partial(
            st.gas_force,
            piston_area=self.piston_area,
            extended_pressure=self.gas_preload_pressure,
            extended_volume=self.gas_volume,
            polytropic_exponent=self.polytropic_exponent,
        )
        measured_over_nominal = x["gas_force"] / gas(stroke)

        def reachable(left):
            ahead = measured_over_nominal * gas(stroke + left) + self.unsprung_mass * G
            return self.energy_flat_force(x, v1, delta_rate, lift, mass, left) >= ahead

        lo, hi = np.full_like(full, 1e-3), full.copy()
        for _ in range(15):
            mid = 0.5 * (lo + hi)
            ok = reachable(mid)
            lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
        return np.where(reachable(full), full, lo)

    def stroke_margin(self):
        """The stroke margin of this step: ``margin``, or with ``margin_slope`` (a gain schedule, off by default)
        ``clip(margin + margin_slope·(F/W − 2), 0, 0.1)`` once there is a flat-force target ``F`` (last
        step's), so that the harder drop keeps more stroke in reserve.  Not used by the benchmark's law: the
        README's research log fits one to Monte-Carlo drops as a reference for the learned margins."""
        if not np.any(self.margin_slope):
            return self.margin
        flat_w = self._s_flat_force / self.config.drop.weight
        scheduled = np.clip(self.margin + self.margin_slope * (flat_w - 2.0), 0.0, 0.1)
        return np.where(self._s_flat_force > 0.0, scheduled, self.margin)

    def energy_flat_force(self, x, v1, delta_rate, lift, mass, left):
        """The flat ground force that absorbs the energy over the stroke ``left`` (N).

        From now on the ground force ramps (tire deflecting, strut nearly locked) from its value
        ``F_g`` to ``F`` and stays there over the stroke left ``ℓ``; its work must absorb the
        kinetic energy and the net weight's work over the travel ``ℓ + (F − F_g)/k_t``::

            F·ℓ + (F² − F_g²)/(2k_t) = ½M·v₁² + ½m·δ̇² + W'·(ℓ + (F − F_g)/k_t)

        a quadratic in ``F`` (the ideal of :func:`gear_env.metrics.ideal_peak_force` with the
        tire's ramp counted as it happens).
        """
        m, k = self.unsprung_mass, self.tire_stiffness
        ground = x["ground_force"]
        net = (mass + m) * G - lift
        energy = 0.5 * mass * np.maximum(v1, 0.0) ** 2 + 0.5 * m * delta_rate**2
        b = left - net / k
        c = energy + net * (left - ground / k) + ground**2 / (2.0 * k)
        return k * (-b + np.sqrt(b * b + 2.0 * np.maximum(c, 0.0) / k))

    def _act(self, obs):
        x = self.decode(obs)
        m = self.unsprung_mass
        delta, delta_rate, v1, a2, lift, mass = self.estimates(x)
        flat = self.flat_force(x, v1, delta_rate, lift, mass)
        target_delta = flat / self.tire_stiffness
        accel = -(self.omega**2) * (delta - target_delta) - 2.0 * self.zeta * self.omega * delta_rate
        desired = x["ground_force"] - m * G + m * accel
        # PI on the strut-force error of the last command.
        error = np.where(np.isnan(self._s_command), 0.0, self._s_command - x["strut_force"])
        self._s_integral += self.ki * error * self.dt
        desired = desired + self.kp * error + self._s_integral
        rate = x["stroke_rate"]
        self._s_rising |= rate > 0.05
        self._s_compressed |= self._s_rising & (rate < 0.0)
        # Rebound: damp toward the static load.
        static = mass * G - lift
        desired = np.where(self._s_compressed, np.minimum(static, x["strut_force"]), desired)
        area, feasible = self.strut_area(x, desired, a2)
        # Anti-windup: the PI only sees the error of forces the orifice could make.
        self._s_command = np.where(np.abs(feasible - desired) > 1e-6 * self.scales["force"], np.nan, feasible)
        self._s_integral = np.where(np.isnan(self._s_command), 0.9 * self._s_integral, self._s_integral)
        return self.action(area)

    def strut_area(self, x, desired, a2):
        """Area command for a desired strut force: clip, subtract gas + friction, invert, lead the lag."""
        rate_now = x["stroke_rate"]
        a1 = G * (1.0 - x["load_factor"])
        rate = rate_now + self.dt * (a1 - a2)  # predicted at the step's end
        other = x["strut_force"] - self.hydraulic_force(x["area"], rate_now)  # gas + friction (+ stop), measured
        low = other + self.hydraulic_force(self.area_max, rate)
        high = other + self.hydraulic_force(self.area_min, rate)
        force = np.clip(desired, np.minimum(low, high), np.maximum(low, high))
        target = self.area_for(force - other, rate)
        return (self.lead(target, x["area"]) if self.lead_gain else target), force


# Shared design helpers -------------------------------------------------------------------------------------


def nominal_drops(controller: Controller, num_envs: int = 1) -> list[dict]:
    """Metrics of ``num_envs`` nominal drops (the controller's own config) run in the environment.

    The design loop of the feedback laws: a gain may be an array of ``num_envs`` values (one
    candidate per sub-environment), so that a whole grid is one batch.
    """
    from baselines.controller import rollout
    from gear_env.envs.drop_test import DropTestVectorEnv

    env = DropTestVectorEnv(num_envs, controller.config, record_metrics=True)
    metrics, _ = rollout(env, controller, seed=0)
    return metrics


def _grid_search(make, grid: np.ndarray, rounds: int = 2) -> float:
    """The gain of ``grid`` (log-spaced, refined ``rounds`` times around the best) minimizing the nominal
    :func:`_design_cost`; ``make(gains)`` builds a controller with an array of gains."""
    grid = np.asarray(grid, dtype=float)
    best = grid[0]
    for _ in range(rounds):
        costs = np.array([_design_cost(m) for m in nominal_drops(make(grid), len(grid))])
        j = int(np.argmin(costs))
        best = grid[j]
        ratio = (grid[1] / grid[0]) if len(grid) > 1 else 2.0
        grid = best * np.geomspace(1.0 / ratio, ratio, len(grid))
    return float(best)


def design_model(config: DropTestConfig, area: float | None = None):
    """The two-mass drop model as a python-control ``nlsys`` around the core's :func:`drop_derivatives`.

    States ``z1, v1, z2, v2`` (the valve taken as ideal), inputs ``orifice_area`` (m²) and
    ``force``, an extra compressive strut force (N) for force-input designs; outputs the strut and
    ground forces.
    """
    import control

    params = dp.pack_drop(config).copy()
    params[st.VALVE_TIME_CONSTANT] = 0.0
    mass, wheel = config.drop.sprung_mass, config.drop.unsprung_mass
    full = np.zeros(len(dp.DROP_STATE))
    out = np.zeros(len(dp.DROP_STATE))

    def _full(x, u):
        full[:4] = x
        full[dp.AREA] = u[0]
        return full, np.array([u[0]])

    def update(t, x, u, p):
        state, command = _full(x, u)
        dp.drop_derivatives(state, params, command, out)
        d = out[:4].copy()
        d[1] -= u[1] / mass
        d[3] += u[1] / wheel
        return d

    def output(t, x, u, p):
        state, command = _full(x, u)
        _, _, gas, hyd, fric, stop, tire = dp.drop_forces(state, params, command)
        return np.array([gas + hyd + fric + stop + u[1], tire])

    return control.nlsys(
        update,
        output,
        states=["z1", "v1", "z2", "v2"],
        inputs=["orifice_area", "force"],
        outputs=["strut_force", "ground_force"],
        name="drop_test",
    )


@functools.lru_cache(maxsize=32)
def linearized_drop(config: DropTestConfig, flat_force_W: float | None = None):
    """Operating point and linearization of :func:`design_model` (python-control).

    With ``flat_force_W`` ``None``: the static equilibrium (``find_operating_point``, the largest
    orifice, no extra force).  Otherwise the flat-force operating point of a drop: the wheel at rest
    on the tire at ``F_g = flat_force_W·W`` (``v̇₂ = 0``), mid-stroke, stroke rate ``v₀/√2`` (the
    speed at half the stroke of a constant deceleration), the orifice area a free input solved for.
    Returns ``(operating point, StateSpace)``.
    """
    import control

    sys = design_model(config)
    strut, drop = config.strut, config.drop
    k = config.tire.stiffness
    if flat_force_W is None:
        weight = drop.sprung_mass * G * (1.0 - drop.lift_ratio)
        from gear_env.simulate.strut import static_stroke

        s0 = static_stroke(strut, weight)
        d0 = drop.weight * (1.0 - drop.lift_ratio) / k
        op = control.find_operating_point(sys, [s0 + d0, 0.0, d0, 0.0], [strut.orifice_area_max, 0.0])
    else:
        force = flat_force_W * drop.weight
        d0 = force / k
        s0 = 0.5 * strut.max_stroke
        v = drop.touchdown_speed / math.sqrt(2.0)
        decel = (force - drop.weight * (1.0 - drop.lift_ratio)) / drop.sprung_mass
        with warnings.catch_warnings():
            # python-control counts the fixed states as constraints and warns; the problem is square.
            warnings.simplefilter("ignore", UserWarning)
            op = control.find_operating_point(
                sys,
                [s0 + d0, v, d0, 0.0],
                [strut.orifice_area, 0.0],
                ix=[0, 1, 3],
                iu=[1],
                derivs=[v, -decel, 0.0, 0.0],
                idx=[1, 3],
            )
    linear = control.linearize(sys, op.states, op.inputs)
    return op, linear


# Metering pin ----------------------------------------------------------------------------------------------

#: Knots of the metering pin's profile, evenly spaced over the stroke.
PIN_KNOTS = 8


def pin_profile(params: np.ndarray, config: DropTestConfig) -> np.ndarray:
    """Log-areas at the knots of a monotone (non-increasing) profile from ``(…, PIN_KNOTS)`` parameters.

    ``params[..., 0]`` is the log-area at full extension, each further entry in ``[0, 1]`` the drop
    to the next knot as a fraction of a third of the valve's log range.
    """
    lo, hi = math.log(config.strut.orifice_area_min), math.log(config.strut.orifice_area_max)
    steps = np.cumsum(np.asarray(params)[..., 1:], axis=-1) * (hi - lo) / 3.0
    first = np.asarray(params)[..., :1]
    return np.clip(np.concatenate([first, first - steps], axis=-1), lo, hi)


def pin_area(stroke: np.ndarray, log_knots: np.ndarray, max_stroke: float) -> np.ndarray:
    """Piecewise-linear (in log-area) interpolation of the knots at ``stroke``, one profile per row."""
    n = log_knots.shape[-1]
    u = np.clip(np.asarray(stroke) / max_stroke, 0.0, 1.0) * (n - 1)
    j = np.minimum(u.astype(int), n - 2)
    frac = u - j
    rows = np.arange(log_knots.shape[0]) if log_knots.ndim == 2 else None
    left = log_knots[rows, j] if rows is not None else log_knots[j]
    right = log_knots[rows, j + 1] if rows is not None else log_knots[j + 1]
    return np.exp(left + frac * (right - left))


@functools.lru_cache(maxsize=32)
def best_metering_pin(config: DropTestConfig, seed: int = 0) -> tuple[float, ...]:
    """Log-areas of the metering pin's knots minimizing the nominal drop's peak ground force (bottoming penalized).

    ``scipy.optimize.differential_evolution`` (vectorized: each generation is one batch of
    :func:`gear_env.simulate.drop_tests` with the lagged valve), the passive optimum as one member
    of the first population; only the first compression is simulated.  Memoized per config.
    """
    from scipy.optimize import differential_evolution

    from gear_env.simulate import drop_tests

    lo, hi = math.log(config.strut.orifice_area_min), math.log(config.strut.orifice_area_max)
    t_end = min(config.duration, 3.0 * config.strut.max_stroke / max(config.drop.touchdown_speed, 0.5))
    smax = config.strut.max_stroke

    def cost(population):
        population = np.atleast_2d(population.T)
        knots = pin_profile(population, config)
        runs = drop_tests([config] * len(knots), lambda t, s: pin_area(s["stroke"], knots, smax), t_end=t_end)
        over = np.array([max(r.metrics["max_stroke"] / smax - 1.0, 0.0) for r in runs])
        return np.array([_design_cost(r.metrics) for r in runs]) + 20.0 * over

    passive = math.log(best_fixed_orifice((config,)))
    bounds = [(lo, hi)] + [(0.0, 1.0)] * (PIN_KNOTS - 1)
    rng = np.random.default_rng(seed)
    init = np.column_stack(
        [rng.uniform(passive - 0.3, min(passive + 1.0, hi), 40)]
        + [rng.uniform(0.0, 0.4, 40) for _ in range(PIN_KNOTS - 1)]
    )
    init[0] = [passive] + [0.0] * (PIN_KNOTS - 1)
    result = differential_evolution(
        cost, bounds, init=init, vectorized=True, updating="deferred", maxiter=40, tol=1e-4, seed=seed, polish=False
    )
    return tuple(pin_profile(result.x, config).tolist())


@register(ENV)
class MeteringPin(DropTestController):
    """A metering pin: the orifice area a monotone piecewise-linear function of the measured stroke.

    What: ``A(s)`` interpolated (linear in log-area) between :data:`PIN_KNOTS` knots spread evenly
    over the stroke, non-increasing (the area closes as the strut slows, keeping the orifice force
    up).  Why: the classical passive answer to a flat force–stroke curve.  How: the knots are
    optimized for the nominal drop (:func:`best_metering_pin`, differential evolution), memoized.
    """

    name = "metering_pin"

    def __init__(self, config: DropTestConfig, scales: dict | None = None):
        super().__init__(config, scales)
        self.log_knots = np.array(best_metering_pin(config))

    def _act(self, obs):
        stroke = obs[:, _S] * self.scales["stroke"]
        return self.action(pin_area(stroke, self.log_knots, self.max_stroke))


# Skyhook ---------------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _skyhook_ratio(config: DropTestConfig) -> float:
    return _grid_search(lambda r: Skyhook(config, ratio=r), np.geomspace(0.5, 40.0, 24))


@register(ENV)
class Skyhook(ForceTracking):
    """Semi-active skyhook: the orifice makes the damper force ``c_sky·v₁`` of a damper to the "sky".

    What: desired hydraulic force ``c_sky·v₁`` (``v₁`` the sprung mass's downward speed, from the
    stroke rate and the tire load cell's rate as in :class:`ForceTracking`) whenever the strut moves
    with it (``v₁·ṡ > 0``), else the largest area; clipped to what the orifice can make and inverted
    with the same prediction and lag lead.  Why: the classical semi-active law for the sprung mass.
    How: ``c_sky = ratio·2·√(k_gas·M)``, the critical damping of the sprung mode of the python-control
    linearization at the static equilibrium (:func:`linearized_drop`), with ``ratio`` from a
    log-grid search on the nominal drop (two refinements, one batch each).
    """

    name = "skyhook"

    def __init__(self, config: DropTestConfig, scales: dict | None = None, ratio=None):
        DropTestController.__init__(self, config, scales)
        _, linear = linearized_drop(config)
        k_gas = -linear.A[1, 0] * config.drop.sprung_mass
        self.critical = 2.0 * math.sqrt(k_gas * config.drop.sprung_mass)
        self.ratio = _skyhook_ratio(config) if ratio is None else np.asarray(ratio, dtype=float)
        self.damping = self.ratio * self.critical

    def _act(self, obs):
        x = self.decode(obs)
        delta, delta_rate, v1, a2, lift, mass = self.estimates(x)
        rate = x["stroke_rate"]
        other = x["strut_force"] - self.hydraulic_force(x["area"], rate)
        hydraulic = np.where(v1 * rate > 0.0, self.damping * v1, 0.0)
        area, _ = self.strut_area(x, other + hydraulic, a2)
        return self.action(area)


# LQR -------------------------------------------------------------------------------------------------------

#: Bryson scales of the discrete LQR: ground force (fraction of W), wheel speed (m/s), strut-force
#: deviation from the operating point (fraction of W) and the commanded force's rate (W/s; 300 W/s
#: builds the ~2.4 W plateau in about 8 ms, an eighth of the wheel's period).  A log-grid on the nominal
#: peak alone would push the rate weight down to where the command chatters again (the peak is flat within
#: 0.015 W over a decade of it while the force steps grow), so the weights are fixed.
LQR_SCALES = {"ground_force_W": 0.05, "wheel_speed": 0.5, "strut_force_W": 1.0, "force_rate_W_per_s": 300.0}


@functools.lru_cache(maxsize=32)
def lqr_design(config: DropTestConfig, rho: float = 1.0) -> dict:
    """Discrete LQR of the wheel on the tire, driven by the strut force through the valve lag.

    Model: python-control linearizes :func:`design_model` at the flat-force operating point
    (:func:`linearized_drop`, 1.12× the ideal force).  The semi-active law makes the strut force the
    control (it inverts the orifice law at the measured stroke rate, which cancels the strut's stroke and
    rate dependence), so the design model is the wheel block of that linearization with the strut force
    as its input: ``δ̈ = (F − k_t·δ)/m`` (``m = 1/B[v2, force]``, ``k_t = C[ground, z2]``), the strut force
    the valve's state: the first-order area lag ``strut.valve_time_constant`` mapped to force by the
    orifice's area → force slope at the operating point (``∂F/∂A = D[strut, area]``), so that in force
    units ``Ḟ = (u − F)/τ`` with ``u`` the commanded force.  ``control.c2d`` (zero-order hold, the control
    period ``config.time_step``), then the previous command as a fourth state and the command's
    step-to-step change ``Δu`` as the input: states ``(δ − δ*, δ̇, F − F*, u₋₁ − F*)``.
    ``control.dlqr`` with Bryson weights (:data:`LQR_SCALES`) per step: ground force ``k_t·δ``, wheel
    speed, strut force, and ``R`` on ``Δu`` (the force rate times the period), scaled by ``rho``.

    Returns ``{"gains", "poles", "continuous_poles", "A", "B", "area_gain"}`` (``poles`` those of the
    discrete closed loop, ``continuous_poles`` their ``ln z / dt``); the command is ``u = u₋₁ − K·x``.
    """
    import control

    ideal = ideal_peak_force(config)
    _, linear = linearized_drop(config, 1.12 * ideal / config.drop.weight)
    inv_m = float(linear.B[3, 1])
    k = float(linear.C[1, 2])
    area_gain = float(linear.D[0, 0])  # ∂F_strut/∂A at the operating point (N/m²)
    dt = config.time_step
    tau = max(config.strut.valve_time_constant, dt / 50.0)  # an ideal valve: a lag far inside a step
    # (δ, δ̇, F): F the strut force the valve makes, F = F_op + ∂F/∂A·(A − A_op); u likewise of the command.
    a = np.array([[0.0, 1.0, 0.0], [-k * inv_m, 0.0, inv_m], [0.0, 0.0, -1.0 / tau]])
    b = np.array([[0.0], [0.0], [1.0 / tau]])
    disc = control.c2d(control.ss(a, b, np.eye(3), np.zeros((3, 1))), dt, method="zoh")
    ad, bd = np.asarray(disc.A), np.asarray(disc.B)
    aa = np.block([[ad, bd], [np.zeros((1, 3)), np.ones((1, 1))]])
    ba = np.vstack([bd, [[1.0]]])
    w = config.drop.weight
    sc = LQR_SCALES
    c_ground = np.array([[k, 0.0, 0.0, 0.0]])
    q = c_ground.T @ c_ground / (sc["ground_force_W"] * w) ** 2
    q += np.diag([0.0, 1.0 / sc["wheel_speed"] ** 2, 1.0 / (sc["strut_force_W"] * w) ** 2, 0.0])
    r = np.array([[rho / (sc["force_rate_W_per_s"] * dt * w) ** 2]])
    gain, _, poles = control.dlqr(aa, ba, q, r)
    return {
        "gains": np.asarray(gain).reshape(-1),
        "poles": np.asarray(poles),
        "continuous_poles": np.log(np.asarray(poles).astype(complex)) / dt,
        "A": aa,
        "B": ba,
        "area_gain": area_gain,
    }


@register(ENV)
class ClippedLQR(ForceTracking):
    """Clipped-optimal semi-active discrete LQR about the flat-force operating point.

    What: :func:`lqr_design` (python-control ``nlsys`` / ``find_operating_point`` / ``linearize``, then
    ``c2d`` at the 1 ms control period and ``dlqr``) gives the gain on the wheel, the valve and the last
    command; each step the command moves by ``Δu = −K·(δ − δ*, δ̇, F − F*, u₋₁ − F*)``, where the
    operating point is the energy-based flat force of :class:`ForceTracking` recomputed online (ground
    target ``F_g*``, ``δ* = F_g*/k_t``, strut force ``F* = F_g* − m·g``), ``F`` the strut load cell.  The
    commanded force is clipped to what the orifice can make at the stroke rate (it can only dissipate),
    the clipped value kept as ``u₋₁`` (anti-windup), and inverted through the orifice law at the
    predicted stroke rate, **without** the lag lead of :class:`ForceTracking`: the valve lag is in the
    design model.  After the first compression it damps the rebound toward the static load as
    :class:`ForceTracking` does (with its lag lead).
    How: fixed Bryson weights (:data:`LQR_SCALES`); the weight on ``Δu`` keeps the commanded force smooth
    (``rho`` scales it, 1 by default).
    """

    name = "lqr"
    lead_gain = 0.0

    def __init__(self, config: DropTestConfig, scales: dict | None = None, rho=1.0):
        DropTestController.__init__(self, config, scales)
        self.rho = np.asarray(rho, dtype=float)
        gains = np.array([lqr_design(config, float(r))["gains"] for r in np.atleast_1d(self.rho)])
        self.gains = gains if np.ndim(self.rho) else gains[0]

    def _reset_state(self, n):
        super()._reset_state(n)
        self._s_last = np.full(n, np.nan)

    def _act(self, obs):
        x = self.decode(obs)
        m = self.unsprung_mass
        delta, delta_rate, v1, a2, lift, mass = self.estimates(x)
        flat = self.flat_force(x, v1, delta_rate, lift, mass)
        force_op = flat - m * G
        strut = x["strut_force"]
        last = np.where(np.isnan(self._s_last), strut, self._s_last)
        k = self.gains.T
        step = -(
            k[0] * (delta - flat / self.tire_stiffness)
            + k[1] * delta_rate
            + k[2] * (strut - force_op)
            + k[3] * (last - force_op)
        )
        desired = last + step
        rate = x["stroke_rate"]
        self._s_rising |= rate > 0.05
        self._s_compressed |= self._s_rising & (rate < 0.0)
        desired = np.where(self._s_compressed, np.minimum(mass * G - lift, strut), desired)
        area, feasible = self.strut_area(x, desired, a2)
        self._s_last = feasible
        # The rebound law is ForceTracking's, with its lag lead.
        area = np.where(self._s_compressed, self.lead(area, x["area"]), area)
        return self.action(area)


# Estimated signals: the in-service sensors --------------------------------------------------------------


class KalmanEstimates:
    """Mixin of a :class:`ForceTracking` law: it acts on the estimates of :mod:`baselines.drop_estimation`, not on
    the raw readings.

    Each step the late, noisy readings update the Kalman filter of the wheel and the strut, which predicts the
    state of now (:func:`baselines.drop_estimation.kalman_step`); the law then reads the estimated stroke,
    stroke rate, tire deflection and rate (the ground force ``k_t·δ̂``), the contact of the filter's test, and
    the valve's area carried from its late reading to now by the controller's own last command through the
    nominal lag.  The strut and gas forces and the accelerometer stay the late readings.

    Args:
        sensors: the sensor specification the filter is designed for (default
            :data:`gear_env.envs.drop_test.IN_SERVICE_SENSORS`, one step late: on perfect sensors the law then
            predicts one step too far).
    """

    def __init__(self, config: DropTestConfig, scales: dict | None = None, sensors=IN_SERVICE_SENSORS, **gains):
        super().__init__(config, scales, **gains)
        self.sensors = sensors
        self.estimator = estimator_design(config, tuple(sorted(self.scales.items())), sensors)

    def _reset_state(self, n):
        super()._reset_state(n)
        self._s_estimate = np.full((n, len(STATES)), np.nan)
        self._s_covariance = np.zeros((n, len(STATES), len(STATES)))
        self._s_area_command = np.full(n, np.nan)

    def decode(self, obs):
        """The estimates of now in place of the readings (see the class docs), the readings kept as ``"sensed"``."""
        sensed = super().decode(obs)
        design = self.estimator
        contact = in_contact(design, sensed["ground_force"])
        fresh = np.isnan(self._s_estimate[:, 0])
        if fresh.any():
            estimate, covariance = initial_estimate(design, sensed["stroke"], sensed["stroke_rate"])
            self._s_estimate = np.where(fresh[:, None], estimate, self._s_estimate)
            self._s_covariance = np.where(fresh[:, None, None], covariance, self._s_covariance)
        measured = np.column_stack([sensed[name] for name in MEASURED])
        inputs = np.column_stack([G * (1.0 - sensed["load_factor"]), sensed["strut_force"], np.full(len(fresh), G)])
        predicted, covariance, filtered = kalman_step(
            design, self._s_estimate, self._s_covariance, measured, inputs, contact
        )
        # The first reading is the prior's: it is updated, not yet carried a step.
        now = np.where(fresh[:, None], filtered, predicted)
        self._s_estimate, self._s_covariance = predicted, covariance
        command = self._s_area_command
        area = np.where(np.isnan(command), sensed["area"], sensed["area"] + self.alpha * (command - sensed["area"]))
        k = design["tire_stiffness"]
        return {
            **sensed,
            "stroke": now[:, 0],
            "stroke_rate": now[:, 1],
            "ground_force": np.where(contact, k * np.maximum(now[:, 2], 0.0), 0.0),
            "area": np.where(fresh, sensed["area"], area),
            "tire_deflection": now[:, 2],
            "tire_deflection_rate": now[:, 3],
            "contact": contact,
            "sensed": sensed,
        }

    def in_contact(self, x):
        return x["contact"]

    def tire_motion(self, x, contact, first, a2):
        return x["tire_deflection"], x["tire_deflection_rate"]

    def action(self, area):
        self._s_area_command = np.clip(area, self.area_min, self.area_max)
        return super().action(area)


@register(ENV)
class ForceTrackingKalman(KalmanEstimates, ForceTracking):
    """:class:`ForceTracking` on the Kalman filter's estimates (:class:`KalmanEstimates`) instead of the raw,
    late readings; designed, as it, on the nominal drop, and for the documented in-service sensors.

    Measured (no gain was set on these figures): on ``DropTest-v1``'s Monte-Carlo suite, all 1,000 drops, 1.906 W
    and 9.0 % bottoming against force_tracking's 2.942 W and 63.9 % (passive 2.555 W, 10.4 %; metering pin
    2.344 W, 9.8 %); the in-service FAR 25 reserve drop 1.824 W against 2.842 W (bottomed).
    The cost on perfect sensors (``DropTest-v0``, where the law predicts a step it need not; ``--quick``):
    nominal 2.400 W against 2.386 W, FAR 25 reserve 1.841 W against 1.818 W, Monte-Carlo (64 drops) 1.938 W
    against 1.927 W.
    """

    name = "force_tracking_kalman"


@register(ENV)
class LQRKalman(KalmanEstimates, ClippedLQR):
    """:class:`ClippedLQR` on the Kalman filter's estimated state (:class:`KalmanEstimates`): the wheel's
    deflection and rate are the filter's, the strut force the load cell's late reading.

    Measured: ``DropTest-v1`` Monte-Carlo (1,000 drops) 1.903 W, 10.3 % bottoming (lqr: 2.930 W, 67.9 %); with
    ``--quick`` on ``DropTest-v0`` nominal 2.404 W against 2.400 W, FAR 25 reserve 1.834 W against 1.816 W.
    """

    name = "lqr_kalman"

    def __init__(self, config: DropTestConfig, scales: dict | None = None, sensors=IN_SERVICE_SENSORS, rho=1.0):
        super().__init__(config, scales, sensors, rho=rho)


@register(ENV)
class ForceTrackingAdaptive(ForceTrackingKalman):
    """:class:`ForceTrackingKalman` with the gas charge estimated at touchdown (:func:`charge_estimate`).

    The gas force of its flat-force target and gas-spring model (:meth:`ForceTracking.flat_force_stroke`) is
    ``P̂₀·A_a·φ(ŝ)``, the fitted charge on the nominal polytrope at the estimated stroke, instead of the noisy
    pressure reading.  The charge is found within 1.1 % through the in-service sensors (a −20 °C day, 26 % below
    the nominal charge; ``tests/test_baselines_robust.py``), but it buys little: the per-step ratio of the
    measured to the nominal gas force that :class:`ForceTracking` uses already follows the charge, and the
    pressure channel's noise (0.25 % of ``P₀``) was not what cost the law its stroke.  Measured:
    ``DropTest-v1`` Monte-Carlo (1,000 drops) 1.908 W, 9.0 % bottoming (force_tracking_kalman 1.906 W); the
    in-service FAR 25 limit drop 1.486 W against 1.467 W.
    """

    name = "force_tracking_adaptive"

    def _reset_state(self, n):
        super()._reset_state(n)
        self._s_charge_sums = np.zeros((n, 2))
        self._s_charge_closed = np.zeros(n, dtype=bool)

    @property
    def gas_charge_estimate(self) -> np.ndarray:
        """The estimated gas pressure at full extension on the day, ``P̂₀`` (Pa), per environment (read-only)."""
        return _read_only(charge_estimate(self._s_charge_sums, self.config))

    def decode(self, obs):
        x = super().decode(obs)
        sensed = x["sensed"]
        pressure = sensed["gas_force"] / self.piston_area
        self._s_charge_sums, self._s_charge_closed = charge_update(
            self._s_charge_sums, self._s_charge_closed, pressure, sensed["stroke"], self.config
        )
        charge = charge_estimate(self._s_charge_sums, self.config)
        x["gas_force"] = charge * self.piston_area * polytrope_shape(x["stroke"], self.config)
        return x
