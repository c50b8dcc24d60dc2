"""Actuator-driven nose-gear retraction as Gymnasium environments.

:class:`RetractionEnv` (its docstring is the environment's documentation: physics, spaces, reward, episode
end, arguments), :class:`RetractionVectorEnv` and their batched core :class:`RetractionSimulator`; in
service (``gear_env/Retraction-v1``), :class:`RetractionInServiceEnv`, :class:`RetractionInServiceVectorEnv`
and :class:`RetractionInServiceSimulator`.
"""

import functools
from dataclasses import replace

import numba
import numpy as np
from gymnasium.vector import AutoresetMode

from gear_env import presets
from gear_env._jit import inline_kernel
from gear_env.envs.base import GearEnv, GearVectorEnv
from gear_env.envs.checks import check_flag, check_weight
from gear_env.envs.core import Simulator, compile_step, write_observation
from gear_env.envs.rendering import Canvas, load_colour
from gear_env.metrics import retraction_metrics
from gear_env.params.retraction import RetractionConfig
from gear_env.physics import integrate
from gear_env.physics import retraction as rt

#: Reference preview points ahead of the stroke, as fractions of the full stroke.
PREVIEW = (0.02, 0.05, 0.1)
#: The force error (fraction of the path's peak) whose square costs ``tracking_weight`` per nominal time.
TRACKING_BAND = 0.1
#: Angle (rad) below ``θ_up`` that counts as reached, as :func:`gear_env.simulate.retraction` counts it.
UPLOCK_TOLERANCE = 1e-9

KNOBS = ("pitch_attitude", "load_factor", "airspeed", "hinge_friction_scale", "supply_pressure")
KNOB_RANGES = {knob: knob + "_range" for knob in KNOBS}

OBSERVATION = (
    "angle",
    "angle_rate",
    "actuator_stroke",
    "actuator_force",
    "load_pressure",
    "reference_force",
    *(f"reference_force_ahead_{f}" for f in PREVIEW),
    "time",
    "peak_actuator_force",
)
OBS_LOW = np.array([-0.5, -5.0, -0.5, -3.0, -1.5, -3.0, -3.0, -3.0, -3.0, 0.0, 0.0], dtype=np.float32)
OBS_HIGH = np.array([1.5, 5.0, 1.5, 3.0, 1.5, 3.0, 3.0, 3.0, 3.0, 2.0, 3.0], dtype=np.float32)
#: ``Retraction-v1`` appends (with ``lock_observation``): the latch's state and the peak lock torque / its limit.
IN_SERVICE_OBSERVATION = OBSERVATION + ("latched", "peak_lock_torque")
IN_SERVICE_OBS_LOW = np.concatenate([OBS_LOW, np.array([0.0, 0.0], dtype=np.float32)])
IN_SERVICE_OBS_HIGH = np.concatenate([OBS_HIGH, np.array([1.0, 5.0], dtype=np.float32)])
# The kernel's bounds: every column either version writes (v0 writes the first 11).
_LOW = IN_SERVICE_OBS_LOW.astype(np.float64)
_HIGH = IN_SERVICE_OBS_HIGH.astype(np.float64)

INFO_KEYS = (
    "time",
    "angle",
    "angle_rate",
    "actuator_stroke",
    "actuator_force",
    "reference_force",
    "load_pressure",
    "servo_input",
)
RECORD = ("angle", "stroke", "actuator_force", "reference_force", "load_pressure")
#: ``Retraction-v1``'s ``info`` adds the latch: ``latched`` (0 or 1), ``lock_torque`` and ``peak_lock_torque`` (N·m).
IN_SERVICE_INFO_KEYS = INFO_KEYS + ("latched", "lock_torque", "peak_lock_torque")
IN_SERVICE_RECORD = RECORD + ("latched", "lock_torque", "peak_lock_torque")

# Per-member floats: the peak |F| so far and its limit; in service, the peak lock torque at the last step,
# whether the hook held the leg then, and for how many steps in a row it has held a still leg.
_PEAK, _LIMIT, _LOCK_PEAK, _WAS_LATCHED, _CALM = range(5)
# Environment-wide constants passed to the kernel (the last five: the in-service latch, 0 in v0).
(
    _ANGLE_SCALE,
    _RATE_SCALE,
    _STROKE_SCALE,
    _FORCE_SCALE,
    _PRESSURE_SCALE,
    _TIME_SCALE,
    _TRACK_WEIGHT,
    _TRACK_SCALE,
    _PEAK_PENALTY,
    _BONUS,
    _NOMINAL_TIME,
    _DURATION,
    _DT,
    _IN_SERVICE,
    _LOCK_LIMIT,
    _LOCK_PENALTY,
    _SETTLE_TIME,
    _SETTLE_RATE,
) = range(18)

#: ``Retraction-v1`` ends *settled* once the hook has held the leg with ``|θ̇| ≤`` :data:`SETTLE_RATE` at every step
#: for this long (s): ten samples, a few periods of the latched leg's ringing (27 ms), so a zero crossing of a
#: ringing rate does not count.
SETTLE_TIME = 0.1
#: ``Retraction-v1``: the still leg's rate bound (rad/s), 0.6 % of its mean rate ``θ_up/nominal_time``.
SETTLE_RATE = 0.0015


def _step_members(
    state, params, command, dt, max_substep, scales, preview, ref_stroke, ref_force, member, steps, record, values,
    obs, sensed, reward, terminated, active, fresh, bad,
):  # fmt: skip
    """Advance the active members one step ``dt`` (:func:`gear_env.physics.integrate.advance_members`), then sense,
    reward and terminate them (with ``fresh``, a reset, only the latter); count failures."""
    n = state.shape[0]
    chunks = min(n, integrate.PARALLEL_CHUNKS)
    failures = 0
    # Each chunk's members are advanced, then updated, in one parallel region (see the drop test's).
    for chunk in numba.prange(chunks):
        start, stop = chunk * n // chunks, (chunk + 1) * n // chunks
        if not fresh:
            integrate.advance_members(
                rt.retraction_derivatives, rt.retraction_stiffness_rate, state, params, command, dt, max_substep,
                active, start, stop,
            )  # fmt: skip
        for i in range(start, stop):
            if not active[i]:
                bad[i] = False
                continue
            failures += _update_one(
                i, state, params, command, scales, preview, ref_stroke, ref_force, member, steps, record, values,
                obs, sensed, reward, terminated, fresh, bad,
            )  # fmt: skip
    return failures


@inline_kernel
def _update_one(
    i, state, params, command, scales, preview, ref_stroke, ref_force, member, steps, record, values, obs, sensed,
    reward, terminated, fresh, bad,
):  # fmt: skip
    bad[i] = False
    for j in range(state.shape[1]):
        if not np.isfinite(state[i, j]):
            bad[i] = True
            return 1
    y, p, u = state[i], params[i], command[i]
    force, stroke, stroke_rate = rt.actuator_force(y, p, u)
    reference = np.interp(stroke, ref_stroke[i], ref_force[i])
    f0 = scales[_FORCE_SCALE]
    in_service = scales[_IN_SERVICE] > 0.0
    hooked = rt.latched(y, p)
    lock_peak = y[rt.PEAK_LOCK]
    r = 0.0
    if fresh:
        steps[i] = 0
        member[i, _PEAK] = abs(force)
        member[i, _LOCK_PEAK] = lock_peak
        member[i, _WAS_LATCHED] = 1.0 if hooked else 0.0
        member[i, _CALM] = 0.0
    else:
        steps[i] += 1
        if not (in_service and member[i, _WAS_LATCHED] > 0.0):  # in service, the path ends at the hook
            error = (force - reference) / scales[_TRACK_SCALE]
            r -= scales[_TRACK_WEIGHT] * error * error
        if abs(force) > member[i, _PEAK]:
            limit = member[i, _LIMIT]
            r -= scales[_PEAK_PENALTY] * (max(abs(force), limit) - max(member[i, _PEAK], limit)) / f0
            member[i, _PEAK] = abs(force)
        if in_service and lock_peak > member[i, _LOCK_PEAK]:
            limit = scales[_LOCK_LIMIT]
            r -= scales[_LOCK_PENALTY] * (max(lock_peak, limit) - max(member[i, _LOCK_PEAK], limit)) / limit
            member[i, _LOCK_PEAK] = lock_peak
    time = steps[i] * scales[_DT]
    if in_service:
        # The bonus when the hook closes; the end once it has held the leg SETTLE_TIME and the leg is still.
        reached = hooked and member[i, _WAS_LATCHED] == 0.0
        member[i, _WAS_LATCHED] = 1.0 if hooked else 0.0
        calm = hooked and abs(y[rt.OMEGA]) <= scales[_SETTLE_RATE] and not fresh
        member[i, _CALM] = member[i, _CALM] + 1.0 if calm else 0.0
        done = member[i, _CALM] * scales[_DT] >= scales[_SETTLE_TIME] - 0.5 * scales[_DT]
    else:
        reached = y[rt.THETA] >= p[rt.UP_LOCK_ANGLE] - UPLOCK_TOLERANCE
        done = reached
    if reached and not fresh:
        late = (time - scales[_NOMINAL_TIME]) / max(scales[_DURATION] - scales[_NOMINAL_TIME], scales[_DT])
        r += scales[_BONUS] * min(1.0, max(0.0, 1.0 - late))
    reward[i] = r
    terminated[i] = done
    if record.shape[0] > 0:
        k = steps[i]
        record[k, i, 0] = y[rt.THETA]
        record[k, i, 1] = stroke
        record[k, i, 2] = force
        record[k, i, 3] = reference
        record[k, i, 4] = y[rt.PRESSURE]
        if record.shape[2] > 5:
            record[k, i, 5] = 1.0 if hooked else 0.0
            record[k, i, 6] = rt.lock_torque(y, p)
            record[k, i, 7] = lock_peak
    sensed[i, 0] = time
    sensed[i, 1] = y[rt.THETA]
    sensed[i, 2] = y[rt.OMEGA]
    sensed[i, 3] = stroke
    sensed[i, 4] = force
    sensed[i, 5] = reference
    sensed[i, 6] = y[rt.PRESSURE]
    sensed[i, 7] = u[0]
    if sensed.shape[1] > 8:
        sensed[i, 8] = 1.0 if hooked else 0.0
        sensed[i, 9] = rt.lock_torque(y, p)
        sensed[i, 10] = lock_peak
    v = values[i]
    v[0] = y[rt.THETA] / scales[_ANGLE_SCALE]
    v[1] = y[rt.OMEGA] / scales[_RATE_SCALE]
    v[2] = stroke / scales[_STROKE_SCALE]
    v[3] = force / f0
    v[4] = y[rt.PRESSURE] / scales[_PRESSURE_SCALE]
    v[5] = reference / f0
    for k in range(preview.shape[0]):
        v[6 + k] = np.interp(stroke + preview[k], ref_stroke[i], ref_force[i]) / f0
    v[6 + preview.shape[0]] = time / scales[_TIME_SCALE]
    v[7 + preview.shape[0]] = member[i, _PEAK] / f0
    if v.shape[0] > 8 + preview.shape[0]:
        v[8 + preview.shape[0]] = 1.0 if hooked else 0.0
        v[9 + preview.shape[0]] = lock_peak / scales[_LOCK_LIMIT]
    if not write_observation(v, obs, i, _LOW, _HIGH):
        bad[i] = True
        return 1
    return 0


_step_serial, _step_threaded = compile_step(_step_members)


def _path(config: RetractionConfig):
    stroke, force = rt.reference_path(config)
    stroke.flags.writeable = force.flags.writeable = False  # shared through the cache
    return stroke, force


_cached_path = functools.lru_cache(maxsize=64)(_path)


def episode_path(config: RetractionConfig):
    """``(stroke, force)`` of :func:`gear_env.physics.retraction.reference_path`, cached by config."""
    try:
        return _cached_path(config)
    except TypeError:  # a reference_table of lists does not hash
        return _path(config)


def observation_scales(config: RetractionConfig) -> dict:
    """The fixed sensor calibration of the observation (see :class:`RetractionEnv`'s table), in SI, from the
    nominal ``config``.

    ``angle`` (``θ_up``, rad), ``angle_rate`` (``ω₀ = θ_up / nominal_time``, rad/s),
    ``stroke`` (``y_up``, the nominal path's full stroke, m), ``force`` (``F₀ = max |F_ref|``
    of the nominal path, N), ``pressure`` (``P_s``, Pa) and ``time`` (``nominal_time``, s).
    """
    stroke, force = episode_path(config)
    angle = config.geometry.up_lock_angle
    return {
        "angle": angle,
        "angle_rate": angle / config.nominal_time,
        "stroke": float(stroke[-1]),
        "force": float(np.abs(force).max()),
        "pressure": config.actuator.supply_pressure,
        "time": config.nominal_time,
    }


class RetractionSimulator(Simulator):
    """``N`` retractions advanced together: the one place wiring physics, reward, observation and termination.

    Arrays (one row per member): ``state`` ``(N, 6)`` in
    :data:`gear_env.physics.retraction.RETRACTION_STATE` layout, ``params``
    packed by :func:`gear_env.physics.retraction.pack_retraction`, ``command``
    ``(N, 1)`` the servo signal held over the last step, ``ref_stroke`` and
    ``ref_force`` ``(N, K)`` each member's path ``F_ref(y)``, ``obs`` ``(N, 11)``
    float32, ``sensed`` ``(N, 8)`` the SI values of :data:`INFO_KEYS`.

    Args:
        num_members: ``N``.
        config: the nominal retraction.
        record: keep each member's trajectory for :meth:`metrics` (``40·N·capacity`` bytes).
        capacity: recorded steps allotted per member before growing.
        pitch_attitude_range, load_factor_range, airspeed_range,
            hinge_friction_scale_range, supply_pressure_range: scenario
            randomization (see :class:`RetractionEnv`); ``None`` keeps the config's value.
        tracking_weight, peak_penalty, peak_limit, uplock_bonus: the reward (see :class:`RetractionEnv`).
    """

    NAME, DEFAULT_CONFIG, STATE = "retraction", presets.F15_RETRACTION, rt.RETRACTION_STATE
    CONFIG_TYPE = RetractionConfig
    KNOBS, KNOB_RANGES, INFO_KEYS, RECORD, OBS_LOW, OBS_HIGH = KNOBS, KNOB_RANGES, INFO_KEYS, RECORD, OBS_LOW, OBS_HIGH
    #: The up-lock hook's torque limit (N·m) of the metrics' ``lock_overload``; ``None``: the config's (v0 records no
    #: hook torque).
    lock_torque_limit = None

    def __init__(
        self,
        num_members: int,
        config: RetractionConfig = presets.F15_RETRACTION,
        *,
        pitch_attitude_range=None,
        load_factor_range=None,
        airspeed_range=None,
        hinge_friction_scale_range=None,
        supply_pressure_range=None,
        tracking_weight: float = 1.0,
        peak_penalty: float = 5.0,
        peak_limit: float = 1.1,
        uplock_bonus: float = 1.0,
        record: bool = True,
        capacity: int | None = None,
    ):
        self.check_config(config)
        weights = {
            name: check_weight(name, value)
            for name, value in (
                ("tracking_weight", tracking_weight),
                ("peak_penalty", peak_penalty),
                ("peak_limit", peak_limit),
                ("uplock_bonus", uplock_bonus),
            )
        }
        given = {
            "pitch_attitude": pitch_attitude_range,
            "load_factor": load_factor_range,
            "airspeed": airspeed_range,
            "hinge_friction_scale": hinge_friction_scale_range,
            "supply_pressure": supply_pressure_range,
        }
        self._setup(num_members, config, config, given, record, capacity, config.time_step, config.max_substep)
        n = self.num_members
        path_stroke, path_force = episode_path(config)
        obs_scales = observation_scales(config)
        full_stroke = obs_scales["stroke"]
        force_scale = obs_scales["force"]
        self.peak_limit = weights["peak_limit"]
        self.scales = np.array(
            [
                obs_scales["angle"],
                obs_scales["angle_rate"],
                full_stroke,
                force_scale,
                obs_scales["pressure"],
                obs_scales["time"],
                weights["tracking_weight"] * config.time_step / config.nominal_time,
                TRACKING_BAND * force_scale,
                weights["peak_penalty"],
                weights["uplock_bonus"],
                config.nominal_time,
                config.duration,
                config.time_step,
                0.0,  # the in-service latch's five constants (RetractionInServiceSimulator)
                1.0,
                0.0,
                SETTLE_TIME,
                SETTLE_RATE,
            ]
        )
        self.preview = np.array(PREVIEW) * full_stroke
        self.ref_stroke = np.tile(path_stroke, (n, 1))
        self.ref_force = np.tile(path_force, (n, 1))
        self.member = np.zeros((n, 5))
        self._values = np.zeros((n, len(self.OBS_LOW)))

    def pack(self, config: RetractionConfig) -> np.ndarray:
        return rt.pack_retraction(config)

    def _knob_fields(self, name: str, value: float) -> tuple:
        """``(group, fields)``: the config group (``"loads"`` or ``"actuator"``) a knob sets, and its fields."""
        if name in ("pitch_attitude", "load_factor", "airspeed"):
            return "loads", {name: value}
        if name == "hinge_friction_scale":
            nominal = self.config.loads
            return "loads", {
                "hinge_viscous": nominal.hinge_viscous * value,
                "hinge_coulomb": nominal.hinge_coulomb * value,
            }
        if name == "supply_pressure":
            return "actuator", {"supply_pressure": value}
        raise ValueError(f"unknown scenario option {name!r}; known: {', '.join(KNOBS)}")

    def with_knob(self, config: RetractionConfig, name: str, value: float) -> RetractionConfig:
        group, fields = self._knob_fields(name, value)
        return replace(config, **{group: replace(getattr(config, group), **fields)})

    def _build(self, draws: dict) -> RetractionConfig:
        """The episode of drawn knob values, each group replaced once (validated once, not once per knob)."""
        groups = {}
        for knob in self.KNOBS:
            if draws.get(knob) is not None:
                group, fields = self._knob_fields(knob, draws[knob] * self.knob_unit(knob))
                groups.setdefault(group, {}).update(fields)
        changes = {group: replace(getattr(self.nominal, group), **fields) for group, fields in groups.items()}
        return replace(self.nominal, **changes) if changes else self.nominal

    def _start(self, i: int, config: RetractionConfig) -> None:
        # A drawn episode's path is new (no use caching it); the nominal one's is cached.
        stroke, force = (
            episode_path(config) if config is self.nominal else rt.reference_path(config, params=self.params[i])
        )
        self.ref_stroke[i] = stroke
        self.ref_force[i] = force
        self.member[i, _LIMIT] = self.peak_limit * float(np.abs(force).max())
        self.state[i] = rt.retraction_initial_state(config, self.params[i])
        self.command[i, 0] = 0.0

    def _kernel_call(self, mask, fresh):
        step = _step_threaded if self._threaded else _step_serial
        return step, (
            self.state,
            self.params,
            self.command,
            self.dt,
            self.max_substep,
            self.scales,
            self.preview,
            self.ref_stroke,
            self.ref_force,
            self.member,
            self.steps,
            self.trajectory,
            self._values,
            self.obs,
            self.sensed,
            self.reward,
            self.terminated,
            mask,
            fresh,
            self._bad,
        )

    def _episode_metrics(self, i, time, series):
        """:func:`gear_env.simulate.retraction`'s metrics of the episode, the force RMS error and peak pressure."""
        columns = {name: series[:, k] for k, name in enumerate(self.RECORD)}
        result = retraction_metrics(time, columns, self.configs[i], self.lock_torque_limit)
        error = columns["actuator_force"] - columns["reference_force"]
        if "latched" in columns and columns["latched"].any():  # in service: the path up to the hook's capture
            error = error[: int(np.argmax(columns["latched"] > 0.0)) + 1]
        result["force_rms_error"] = float(np.sqrt(np.mean(error**2)))
        result["peak_pressure"] = float(np.abs(columns["load_pressure"]).max())
        return result

    # Rendering ------------------------------------------------------------------------------------

    def frame(self, i: int, height: int = 400, width: int = 600) -> np.ndarray:
        """An ``(height, width, 3)`` uint8 picture of member ``i``: the linkage and the force path.

        Left, side view (nose to the right): the airframe line, the trunnion
        (black), the leg to the axle and the wheel (grey), the actuator from its
        airframe point to the leg, coloured from blue (no load) to red
        (``2·F₀``), and the up-lock direction (dashed green).  Right, the
        force–displacement inset: ``F_ref(y)`` in grey, the path traced so far
        in red (when recording), the current point in black.
        """
        canvas = Canvas(height, width)
        p = self.params[i]
        theta = float(self.state[i, rt.THETA])
        scale = 0.42 * height
        col0, row0 = 0.12 * width, 0.3 * height

        def at(x, z):
            return col0 + x * scale, row0 - z * scale

        span = p[rt.AXLE_DISTANCE]
        canvas.fill(row0 - 0.45 * scale, row0 - 0.45 * scale + 3, 0, 0.62 * width, (150, 150, 150))
        up = p[rt.UP_LOCK_ANGLE]
        for k in range(0, 10, 2):
            a, b = at(*rt.leg_point(up, span * k / 10, 0.0)), at(*rt.leg_point(up, span * (k + 1) / 10, 0.0))
            canvas.line(*a, *b, (40, 160, 60), 1)
        axle = at(*rt.leg_point(theta, span, 0.0))
        canvas.line(*at(0.0, 0.0), *axle, (110, 110, 110), 7)
        wheel = self.configs[i].geometry.wheel_radius * scale
        canvas.disc(*axle, wheel, (40, 40, 40))
        canvas.disc(*axle, 0.45 * wheel, (170, 170, 170))
        attach = at(p[rt.ATTACH_X], p[rt.ATTACH_Z])
        leg_end = at(*rt.leg_point(theta, p[rt.LEG_ATTACH_DISTANCE], p[rt.LEG_ATTACH_OFFSET]))
        force = self.sensed[i, 4]
        f0 = self.scales[_FORCE_SCALE]
        canvas.line(*attach, *leg_end, load_colour(abs(force) / (2.0 * f0)), 5)
        canvas.fill(attach[1] - 5, attach[1] + 5, attach[0] - 5, attach[0] + 5, (0, 0, 0))
        canvas.disc(*at(0.0, 0.0), 7, (0, 0, 0))
        # Inset: force against stroke, force axis 0 to 1.5·F₀.
        left, right, top, bottom = 0.65 * width, 0.97 * width, 0.08 * height, 0.55 * height
        canvas.fill(bottom, bottom + 2, left, right, (0, 0, 0))
        canvas.fill(top, bottom, left - 2, left, (0, 0, 0))
        y_full, f_top = self.scales[_STROKE_SCALE], 1.5 * f0

        def inset(stroke, value):
            return left + np.asarray(stroke) / y_full * (right - left), bottom - np.asarray(value) / f_top * (
                bottom - top
            )

        canvas.points(*inset(self.ref_stroke[i], self.ref_force[i]), (150, 150, 150), 2)
        if self.record:
            traced = self.trajectory[: int(self.steps[i]) + 1, i]
            canvas.points(*inset(traced[:, 1], traced[:, 2]), (220, 40, 40), 2)
        canvas.points(*inset(self.sensed[i, 3], force), (0, 0, 0), 5)
        return canvas.image


class RetractionEnv(GearEnv):
    """One actuator-driven retraction, ``gear_env/Retraction-v0``.

    ## Description

    The F-15-like nose gear of MODEL.md section 6 swings forward about its
    trunnion from the down-lock (``θ = 0``) to the up-lock (``θ_up``, 95°), pulled
    by the servo-hydraulic actuator of section 5 (compressible oil column,
    leakage, relief valve at the supply pressure) against gravity at a nose-up
    pitch and load factor, the air drag of leg and wheel and hinge friction.  The
    agent is the servo valve: every ``time_step`` (10 ms) it sets the spool signal
    ``x``.  The task is the paper's: follow the force–displacement path
    ``F_ref(y)`` of a constant-velocity retraction finishing in
    ``nominal_time`` (7 s), computed from the geometry and the episode's flight
    condition (:func:`gear_env.physics.retraction.reference_path`; a measured
    ``config.reference_table`` replaces it), reach the up-lock, and keep the peak
    actuator load down.  Full input (``x = 1``) reaches the up-lock of the preset in
    6.37 s with a peak of 8.94 kN against the path's 3.90 to 9.24 kN.

    Physics and integration are the package's own
    (:func:`gear_env.physics.retraction.retraction_derivatives`,
    :func:`gear_env.physics.integrate.advance_members`): the environment with the same
    inputs reproduces :func:`gear_env.simulate.retraction` (mode ``"actuator"``).

    :class:`RetractionSimulator` is the batched core (state, reward, observation,
    termination); :class:`RetractionEnv` is one retraction,
    :class:`RetractionVectorEnv` runs ``num_envs`` in one integrator call.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``:

    | Num | Action | Min | Max |
    |-----|--------|-----|-----|
    | 0 | servo (spool) signal ``x``, held over the step | -1 (full reverse) | 1 (full open, retracting) |

    Actions outside ``[-1, 1]`` are clipped.  A NaN or infinite action raises
    ``ValueError`` and leaves the environment exactly as it was.

    ## Observation Space

    ``Box(low, high, (11,), float32)``, sensors scaled to order one and clipped to
    the bounds.  The scales are fixed per environment (calibration to the nominal
    ``config``): ``θ_up``; ``ω₀ = θ_up / nominal_time``; ``y_up`` the full stroke
    ``ℓ(0) − ℓ(θ_up)`` (0.42 m); ``F₀ = max F_ref`` of the nominal path (9.24 kN);
    ``P_s`` the nominal supply pressure (3,000 psi).

    | Num | Observation | Unit before scaling | Min | Max |
    |-----|-------------|---------------------|-----|-----|
    | 0 | leg angle / ``θ_up`` (resolver) | rad | -0.5 | 1.5 |
    | 1 | leg angle rate / ``ω₀`` | rad/s | -5 | 5 |
    | 2 | actuator stroke ``y`` / ``y_up`` (LVDT) | m | -0.5 | 1.5 |
    | 3 | actuator force / ``F₀`` (load cell, positive pulling) | N | -3 | 3 |
    | 4 | load pressure / ``P_s`` (pressure transducers) | Pa | -1.5 | 1.5 |
    | 5 | ``F_ref(y)`` / ``F₀`` | N | -3 | 3 |
    | 6–8 | preview ``F_ref(y + f·y_up)`` / ``F₀``, ``f`` = 0.02, 0.05, 0.1 (:data:`PREVIEW`) | N | -3 | 3 |
    | 9 | time / ``nominal_time`` (makes the time bonus Markov) | s | 0 | 2 |
    | 10 | peak ``|F|`` so far / ``F₀`` (the peak penalty Markov at the nominal loads) | N | 0 | 3 |

    ## Rewards

    With ``F`` the actuator force and ``F₀`` as above, each step gives the sum of:

    * tracking, ``−tracking_weight·((F − F_ref(y)) / (TRACKING_BAND·F₀))²·Δt/nominal_time``:
      the task itself, a force profile that a structure and an actuator are
      designed for; normalized so that an RMS error of ``TRACKING_BAND`` (10 %) of
      the path's peak over the nominal time costs ``tracking_weight`` (1).
    * peak load, ``−peak_penalty·(max(P_k, F_lim) − max(P_{k−1}, F_lim))/F₀`` with
      ``P_k`` the largest ``|F|`` so far and ``F_lim = peak_limit·max F_ref`` of the
      episode's path (``peak_limit`` 1.1): the actuator and its attachments are
      sized for a limit load, and an average tracking error would trade a short
      spike (a pressure surge of the stiff oil column after a sudden valve
      command, or a slam into the up-lock) for a small gain elsewhere.  Over an
      episode it sums to ``−peak_penalty·(peak − F_lim)⁺/F₀`` (``peak_penalty`` 5).
    * up-lock bonus, once, on reaching ``θ_up``: ``uplock_bonus`` (1) if at or
      before ``nominal_time``, falling linearly to 0 at ``config.duration``: the
      gear must stow (a stall or a crawl tracks part of the path but fails the
      mission), and a smooth decay instead of a cliff at 7 s keeps the trade
      between a little early and a little late graded.

    ## Starting State

    At rest on the down-lock with no load pressure
    (:func:`gear_env.physics.retraction.retraction_initial_state`), the servo at 0.
    With randomization, the scenario knobs are drawn uniformly from their ranges
    with ``np_random`` at every reset; the path ``F_ref`` is the episode's.

    ## Episode End

    * Termination: the leg reaches the up-lock, ``θ ≥ θ_up`` (the physical end of
      the task; the lock engages).
    * Truncation: only by the registered ``max_episode_steps`` (1200 steps, the
      default preset's ``duration`` at 10 ms) through Gymnasium's ``TimeLimit``; a
      ``config`` of another duration wants ``gym.make(..., max_episode_steps=n)``
      with its own ``n``;
      :class:`RetractionEnv` itself never truncates, :class:`RetractionVectorEnv`
      truncates itself at its ``max_episode_steps``.
    * A non-finite state raises ``FloatingPointError`` naming the state; no NaN
      observation is ever returned.

    ## Information

    Every ``reset`` and ``step``, SI: ``time`` (s), ``angle`` (rad),
    ``angle_rate`` (rad/s), ``actuator_stroke`` (m), ``actuator_force`` (N),
    ``reference_force`` (N, ``F_ref`` at the stroke), ``load_pressure`` (Pa),
    ``servo_input`` (-, held over the last step).  On a terminating step, and on
    every step at or after ``config.duration``, also ``metrics``: those of
    :func:`gear_env.simulate.retraction` over the episode (``retraction_time`` (s,
    NaN if not reached), ``reached_uplock``, ``peak_actuator_force`` (N),
    ``final_angle`` (rad), ``retraction_work`` (J)) plus ``force_rms_error`` (N,
    RMS of ``F − F_ref(y)`` over the samples) and ``peak_pressure`` (Pa, largest
    ``|P_L|``).

    ## Arguments

    ```python
    import gymnasium as gym
    import gear_env

    env = gym.make("gear_env/Retraction-v0", load_factor_range=(0.8, 2.0), airspeed_range=(60.0, 100.0))
    obs, info = env.reset(seed=0, options={"pitch_attitude": 0.1})
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = gym.make_vec("gear_env/Retraction-v0", num_envs=1024)  # RetractionVectorEnv, self-truncating
    ```

    * ``config``: a :class:`gear_env.params.RetractionConfig`, default
      :data:`gear_env.presets.F15_RETRACTION`.
    * ``render_mode``: ``None``, ``"rgb_array"`` or ``"human"``.
    * Scenario randomization, each ``None`` (default: the config's value) or a
      ``(low, high)`` pair drawn uniformly at every reset:
      ``pitch_attitude_range`` (rad), ``load_factor_range`` (-), ``airspeed_range``
      (m/s), ``hinge_friction_scale_range`` (factor on both hinge friction
      torques), ``supply_pressure_range`` (Pa).  Every corner of the box must give
      a valid config (checked at construction).
    * ``tracking_weight``, ``peak_penalty``, ``peak_limit``, ``uplock_bonus``: the reward above.
    * ``reset(options=...)`` pins knobs for one episode: ``pitch_attitude`` (rad),
      ``load_factor``, ``airspeed`` (m/s), ``hinge_friction_scale`` (-),
      ``supply_pressure`` (Pa).  An unknown key or a value that is not finite or
      that the config dataclasses reject raises ``ValueError`` naming the key.

    Every randomized reset computes the episode's path (about 2.5 ms); the
    nominal config's is computed once.

    ## Version History

    * v0: initial version.
    * v1 (``gear_env/Retraction-v1``, :class:`RetractionInServiceEnv`, :class:`RetractionInServiceVectorEnv`): the
      retraction in service (MODEL.md section 9, :data:`gear_env.presets.F15_RETRACTION_IN_SERVICE`): the up-lock
      hook latches and holds the leg, the actuator's chambers follow the stroke, the piston weighs; a reward term
      on the hook's load above its design limit; the episode ends once the hook holds a still leg.

    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    Simulator = RetractionSimulator


class RetractionVectorEnv(GearVectorEnv):
    """``num_envs`` retractions stepped by one batched integrator call; Gymnasium 1.x vector conventions.

    Same spaces, reward, termination and info as :class:`RetractionEnv`;
    sub-environment ``i`` reset with ``seed=s`` equals ``RetractionEnv.reset(seed=s + i)``
    (see :class:`gear_env.envs.base.GearVectorEnv`).

    Args:
        num_envs: number of sub-environments.
        config, pitch_attitude_range, ..., uplock_bonus: as :class:`RetractionEnv`.
        max_episode_steps: self-truncation (default ``config.duration / config.time_step``; ``gym.make_vec``
            passes the registered 1200 unless given another, so a ``config`` of another duration wants its own).
        autoreset_mode: ``NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``
            (reset with ``options={"reset_mask": mask}``).
        record_metrics: record trajectories for ``info["metrics"]`` and the
            traced path of the frame (``40·num_envs·(max_episode_steps + 1)``
            bytes, 197 MB at 4096).
        render_mode: ``None`` or ``"rgb_array"`` (a tuple of frames).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50, "autoreset_mode": AutoresetMode.NEXT_STEP}
    Simulator = RetractionSimulator


# In service (Retraction-v1) ------------------------------------------------------------------------------------


class RetractionInServiceSimulator(RetractionSimulator):
    """The batched core of ``Retraction-v1``: :class:`RetractionSimulator` with the latch's reward, end and sensors.

    Arrays as :class:`RetractionSimulator`'s; ``obs`` ``(N, 13)`` with ``lock_observation`` (``(N, 11)``
    without), ``sensed`` ``(N, 11)`` the SI values of :data:`IN_SERVICE_INFO_KEYS`.

    Args:
        num_members, config, ...: as :class:`RetractionSimulator` (``config`` default
            :data:`gear_env.presets.F15_RETRACTION_IN_SERVICE`; its ``geometry.latch`` must be on).
        lock_penalty: weight of the lock-load penalty (:class:`RetractionInServiceEnv`), default 5.
        lock_torque_limit: the design limit ``τ_lim`` (N·m) the penalty counts from; ``None``:
            :func:`gear_env.physics.retraction.lock_torque_limit` of ``config`` (5.94 kN·m).
        lock_observation: append the latch's two observation columns (default ``True``); ``False`` keeps
            v0's 11 columns, which the controllers and policies designed on ``Retraction-v0`` read.
    """

    DEFAULT_CONFIG = presets.F15_RETRACTION_IN_SERVICE
    INFO_KEYS, RECORD = IN_SERVICE_INFO_KEYS, IN_SERVICE_RECORD
    OBS_LOW, OBS_HIGH = IN_SERVICE_OBS_LOW, IN_SERVICE_OBS_HIGH

    def __init__(
        self,
        num_members: int,
        config: RetractionConfig = presets.F15_RETRACTION_IN_SERVICE,
        *,
        lock_penalty: float = 5.0,
        lock_torque_limit: float | None = None,
        lock_observation: bool = True,
        **kwargs,
    ):
        self.check_config(config)
        if not config.geometry.latch:
            raise ValueError("config.geometry.latch must be True for Retraction-v1 (the hook ends the episode)")
        penalty = check_weight("lock_penalty", lock_penalty)
        if lock_torque_limit is None:
            limit = rt.lock_torque_limit(config)
        else:
            limit = check_weight("lock_torque_limit", lock_torque_limit)
            if limit <= 0.0:
                raise ValueError(f"lock_torque_limit must be positive, got {lock_torque_limit!r}")
        if not check_flag("lock_observation", lock_observation):
            self.OBS_LOW, self.OBS_HIGH = OBS_LOW, OBS_HIGH
        super().__init__(num_members, config, **kwargs)
        self.lock_torque_limit = limit
        self.scales[_IN_SERVICE] = 1.0
        self.scales[_LOCK_LIMIT] = limit
        self.scales[_LOCK_PENALTY] = penalty


class RetractionInServiceEnv(RetractionEnv):
    """``gear_env/Retraction-v1``: the retraction in service, where the last centimetres are the hard part.

    ## Description

    ``Retraction-v0``'s nose gear and actuator (:class:`RetractionEnv`) with the three pieces MODEL.md section 9 adds,
    all on in :data:`gear_env.presets.F15_RETRACTION_IN_SERVICE` (**chosen** values,
    :class:`gear_env.params.RetractionGeometry`):

    * **The up-lock latches.**  The first time ``θ ≥ θ_up`` the hook captures the leg and from then on holds it
      both ways, a spring-damper about ``θ_up`` (5e6 N·m/rad, 4e3 N·m·s/rad: a hook and fitting of 5,000 N/mm
      at a roller 1 m from the trunnion, damping ratio 0.09), where v0 had a stop that only pushes back.  Its
      torque ``τ_lock`` and the running peak ``peak_lock_torque`` (held within the integration's sub-steps) are
      part of the state (:data:`gear_env.physics.retraction.RETRACTION_STATE`).  The hook's **design limit**
      ``τ_lim`` = 5.94 kN·m (:func:`gear_env.physics.retraction.lock_torque_limit`) is the stowed leg's weight
      moment at the F-15's limit load factor, ``m·d·g·7.33`` (82.6 kg·m × 9.81 m/s² × 7.33): the hook is sized
      to hold the stowed gear through a limit manoeuvre, so an arrival that loads it more makes the retraction
      its design case.  Full input arrives at 0.52 rad/s and loads it to 10.3 kN·m (1.7 ``τ_lim``); the
      benchmark's ``lqr_cushion`` arrives at 0.16 rad/s, 2.96 kN·m on the nominal retraction.
    * **The chambers follow the stroke.**  ``V_1 = V_d + c_y·y``, ``V_2 = V_d + c_y·(y_up − y)`` with
      ``V_d`` = 4.57e-4 m³ (v0's oil, ``4·V``, split into two chambers and their lines), so the oil column's
      stiffness ``K_B·c_y²·(1/V_1 + 1/V_2)`` is v0's at mid-stroke and 10 % stiffer at either end.
    * **The piston weighs**: the 5 kg piston and rod's weight along the actuator's axis (3 to 11 N·m on the leg).

    The agent is again the servo valve; the task is v0's path to the up-lock, now arriving slowly enough for
    the hook, then holding still.

    ## Action Space

    As v0: ``Box(-1, 1, (1,), float32)``, the servo signal ``x`` held over the 10 ms step (clipped; NaN or
    infinite raises ``ValueError`` and changes nothing).

    ## Observation Space

    ``Box(low, high, (13,), float32)``: v0's 11 columns (:class:`RetractionEnv`'s table; the calibration
    :func:`observation_scales` of the in-service preset, ``F₀`` = 9.27 kN with the piston's weight) and:

    | Num | Observation | Unit before scaling | Min | Max |
    |-----|-------------|---------------------|-----|-----|
    | 11 | the hook holds the leg (0 or 1) | - | 0 | 1 |
    | 12 | peak lock torque so far / ``τ_lim`` (makes the lock penalty Markov) | N·m | 0 | 5 |

    ``lock_observation=False`` keeps v0's 11 columns (:data:`OBSERVATION`), which the controllers and policies
    designed on ``Retraction-v0`` read (the benchmark's ``in_service_*`` suites).

    ## Rewards

    v0's terms with two changes, and a third term:

    * tracking: v0's, while the hook is open (the path ends at the hook);
    * peak actuator load: v0's, over the whole episode: it (and observation 10) also counts the actuator pushing
      on the closed hook until the episode ends, about 0.3 s after capture (at full input it stalls there at
      supply pressure, about 20 kN), where ``info["metrics"]["peak_actuator_force"]`` stops at the capture as
      v0's does: a controller that keeps driving into the latched hook is charged for it;
    * lock load, ``−lock_penalty·(max(Z_k, τ_lim) − max(Z_{k−1}, τ_lim))/τ_lim`` with ``Z_k`` the peak lock
      torque at step ``k``: over an episode ``−lock_penalty·(peak − τ_lim)⁺/τ_lim`` (``lock_penalty`` 5, so an
      arrival at 1.2 ``τ_lim`` costs as much as the up-lock bonus);
    * up-lock bonus: v0's, on the step the hook closes.

    ## Starting State

    As v0 (at rest on the down-lock, the hook open).

    ## Episode End

    * Termination: **locked and settled**, once the hook has held the leg with ``|θ̇| ≤`` :data:`SETTLE_RATE`
      (0.0015 rad/s) at every step for :data:`SETTLE_TIME` (0.1 s, ten steps: a zero crossing of the latched
      leg's 27 ms ringing does not count).  Reaching ``θ_up`` does not end the episode.
    * Truncation and non-finite states: as v0 (1200 steps).

    ## Information

    v0's keys and ``latched`` (0 or 1), ``lock_torque`` and ``peak_lock_torque`` (N·m) every step.  The
    ``metrics`` add ``peak_lock_torque`` (N·m), ``lock_torque_limit`` (N·m, the limit the penalty counts from) and
    ``lock_overload`` (``True`` when the peak is above it); ``force_rms_error`` is over the samples up to the hook's
    capture, ``peak_pressure`` over the episode.

    ## Arguments

    ```python
    import gymnasium as gym
    import gear_env

    env = gym.make("gear_env/Retraction-v1", load_factor_range=(0.8, 1.5))
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    info["peak_lock_torque"]

    envs = gym.make_vec("gear_env/Retraction-v1", num_envs=256)  # RetractionInServiceVectorEnv
    ```

    * ``config``: a :class:`gear_env.params.RetractionConfig` with ``geometry.latch`` on, default
      :data:`gear_env.presets.F15_RETRACTION_IN_SERVICE`.
    * ``lock_penalty`` (5), ``lock_torque_limit`` (``None``: ``τ_lim`` of the config), ``lock_observation``
      (``True``): above.
    * Every v0 argument: ``render_mode``, the randomization ranges, ``tracking_weight``, ``peak_penalty``,
      ``peak_limit``, ``uplock_bonus``; ``reset(options=...)`` as v0.
    """

    Simulator = RetractionInServiceSimulator


class RetractionInServiceVectorEnv(RetractionVectorEnv):
    """``num_envs`` in-service retractions in one integrator call; see :class:`RetractionInServiceEnv`.

    Its recorded trajectories have eight columns (:data:`IN_SERVICE_RECORD`), so ``record_metrics`` costs
    ``64·num_envs·(max_episode_steps + 1)`` bytes, 315 MB at 4096.
    """

    Simulator = RetractionInServiceSimulator
