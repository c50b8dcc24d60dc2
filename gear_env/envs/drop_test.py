"""Semi-active landing-gear drop test as Gymnasium environments.

:class:`DropTestEnv` (its docstring is the environment's documentation: physics, spaces, reward, episode
end, arguments), :class:`DropTestVectorEnv` and their batched core :class:`DropTestSimulator`; in service
(``gear_env/DropTest-v1``), :class:`DropTestInServiceEnv`, :class:`DropTestInServiceVectorEnv` and
:class:`DropTestInServiceSimulator`.
"""

import math
from dataclasses import dataclass, replace

import numba
import numpy as np
from gymnasium.vector import AutoresetMode

from gear_env import metrics, presets, units
from gear_env._jit import inline_kernel
from gear_env.envs.base import GearEnv, GearVectorEnv
from gear_env.envs.checks import check_range, check_weight
from gear_env.envs.core import Simulator, compile_step, write_observation
from gear_env.envs.rendering import Canvas, load_colour
from gear_env.envs.sensors import SensorBank, SensorModel, read_sensors
from gear_env.params.drop import DropTestConfig
from gear_env.physics import drop as dp
from gear_env.physics import integrate
from gear_env.physics import strut as st

#: Seconds the settling conditions must hold in a row to terminate.
SETTLE_HOLD = 0.1

#: The scenario knobs ``reset(options=...)`` may pin, in SI.
KNOBS = ("sink_rate", "sprung_mass", "lift_ratio", "friction_coefficient", "extended_pressure")
#: Constructor keyword of each knob's randomization range.
KNOB_RANGES = {
    "sink_rate": "sink_rate_range",
    "sprung_mass": "sprung_mass_scale_range",
    "lift_ratio": "lift_ratio_range",
    "friction_coefficient": "friction_coefficient_range",
    "extended_pressure": "extended_pressure_scale_range",
}

#: Names of the observation entries (see :class:`DropTestEnv`'s table).
OBSERVATION = (
    "stroke",
    "stroke_rate",
    "gas_pressure",
    "strut_force",
    "ground_force",
    "orifice_area",
    "load_factor",
    "peak_ground_force",
)
OBS_LOW = np.array([-0.5, -3.0, 0.0, -5.0, 0.0, -1.0, -5.0, 0.0], dtype=np.float32)
OBS_HIGH = np.array([1.5, 3.0, 5.0, 10.0, 10.0, 1.0, 10.0, 10.0], dtype=np.float32)

#: Keys of ``info`` on every step (SI), in the order of the core's ``sensed`` columns.
INFO_KEYS = ("time", "stroke", "stroke_rate", "strut_force", "ground_force", "orifice_area", "gas_pressure")
#: Columns of the recorded trajectory, what :func:`gear_env.metrics.drop_metrics` needs.
RECORD = ("stroke", "stroke_rate", "strut_force", "ground_force", "tire_deflection")

# Per-member floats and flags of the core (column indices); _SHOWN_PEAK: the peak of the measured ground force.
_WEIGHT, _TARGET, _PEAK, _SHOWN_PEAK = range(4)
_CONTACT, _RISING, _COMPRESSED, _BOTTOMED, _BOUNCED, _SETTLED_FOR = range(6)
# Environment-wide constants passed to the kernel.
_V_SCALE, _P_SCALE, _W_SCALE, _G, _BAND, _HOLD, _BOTTOM_PENALTY, _BOUNCE_PENALTY, _DT = range(9)


def _step_members(
    state,
    params,
    command,
    dt,
    max_substep,
    scales,
    member,
    flags,
    steps,
    record,
    obs,
    sensed,
    reward,
    terminated,
    active,
    fresh,
    bad,
    low,
    high,
    sensors,
):
    """Advance the active members one step ``dt`` (:func:`gear_env.physics.integrate.advance_members`), then
    sense, reward and terminate them; with ``fresh`` (a reset) only the latter, at their start.

    Marks ``bad[i]`` where the state (checked before anything is written) or an
    observation is not finite; returns the number of such members.  ``low``,
    ``high`` are the observation bounds (float64); ``sensors`` is ``None`` for
    perfect sensors or the ``(key, bias, history, noise)`` arrays of a
    :class:`gear_env.envs.sensors.SensorBank`.  Columns of ``obs``, ``sensed``
    and ``record`` beyond v0's (the in-service wheel speed, temperature, drag
    and fore-aft series) are written where the arrays have them.
    """
    n = state.shape[0]
    chunks = min(n, integrate.PARALLEL_CHUNKS)
    failures = 0
    # Each chunk's members are advanced, then updated, in one parallel region: one loop each, as tight as two
    # kernels' (one loop doing both ran 4-19 % slower a member), the chunk's rows still in cache.
    for chunk in numba.prange(chunks):
        start, stop = chunk * n // chunks, (chunk + 1) * n // chunks
        if not fresh:
            integrate.advance_members(
                dp.drop_derivatives, dp.drop_stiffness_rate, state, params, command, dt, max_substep, active, start,
                stop,
            )  # fmt: skip
        values = np.empty(obs.shape[1])
        for i in range(start, stop):
            if not active[i]:
                bad[i] = False
                continue
            failures += _update_one(
                i,
                state,
                params,
                command,
                scales,
                member,
                flags,
                steps,
                record,
                obs,
                sensed,
                reward,
                terminated,
                fresh,
                bad,
                values,
                low,
                high,
                sensors,
            )
    return failures


@inline_kernel
def _update_one(
    i,
    state,
    params,
    command,
    scales,
    member,
    flags,
    steps,
    record,
    obs,
    sensed,
    reward,
    terminated,
    fresh,
    bad,
    values,
    low,
    high,
    sensors,
):
    bad[i] = False
    for j in range(state.shape[1]):
        if not np.isfinite(state[i, j]):
            bad[i] = True
            return 1
    y, p, u = state[i], params[i], command[i]
    stroke, rate, gas, hydraulic, friction, stop, ground, drag, ground_speed = dp.drop_loads(y, p, u)
    strut = gas + hydraulic + friction + stop
    area = dp.valve_area(y, p, u)
    weight = member[i, _WEIGHT]
    gain = 0.0
    if fresh:
        steps[i] = 0
        for k in range(flags.shape[1]):
            flags[i, k] = 0
        member[i, _PEAK] = ground
    else:
        steps[i] += 1
        if ground > member[i, _PEAK]:
            gain = (ground - member[i, _PEAK]) / weight
            member[i, _PEAK] = ground
    r = -gain
    if stroke > p[st.MAX_STROKE] and flags[i, _BOTTOMED] == 0:
        flags[i, _BOTTOMED] = 1
        r -= scales[_BOTTOM_PENALTY]
    # Contact as metrics.drop_metrics counts it: positive tire deflection.
    if y[dp.Z2] > 0.0:
        flags[i, _CONTACT] = 1
    elif flags[i, _CONTACT] == 1 and flags[i, _BOUNCED] == 0:
        flags[i, _BOUNCED] = 1
        r -= scales[_BOUNCE_PENALTY]
    # End of the first compression, as metrics.first_compression_end: the rate turns from positive.
    if rate > 0.0:
        flags[i, _RISING] = 1
    elif flags[i, _RISING] == 1 and flags[i, _CONTACT] == 1:
        flags[i, _COMPRESSED] = 1
    band = scales[_BAND]
    calm = abs(ground - member[i, _TARGET]) <= band * weight and abs(rate) <= band * scales[_V_SCALE]
    if flags[i, _COMPRESSED] == 1 and calm:
        flags[i, _SETTLED_FOR] += 1
    else:
        flags[i, _SETTLED_FOR] = 0
    reward[i] = r
    terminated[i] = flags[i, _SETTLED_FOR] >= scales[_HOLD]
    pressure = gas / p[st.PISTON_AREA]
    if record.shape[0] > 0:
        k = steps[i]
        record[k, i, 0] = stroke
        record[k, i, 1] = rate
        record[k, i, 2] = strut
        record[k, i, 3] = ground
        record[k, i, 4] = y[dp.Z2]
        if record.shape[2] > 5:  # metrics.IN_SERVICE_SERIES
            record[k, i, 5] = pressure
            record[k, i, 6] = y[dp.GAS_TEMPERATURE]
            record[k, i, 7] = drag
            record[k, i, 8] = y[dp.WHEEL_SPEED]
            record[k, i, 9] = ground_speed
            record[k, i, 10] = y[dp.FORE_AFT]
    sensed[i, 0] = steps[i] * scales[_DT]
    sensed[i, 1] = stroke
    sensed[i, 2] = rate
    sensed[i, 3] = strut
    sensed[i, 4] = ground
    sensed[i, 5] = area
    sensed[i, 6] = pressure
    if sensed.shape[1] > 7:
        sensed[i, 7] = y[dp.GAS_TEMPERATURE]
        sensed[i, 8] = y[dp.WHEEL_SPEED]
        sensed[i, 9] = drag
        sensed[i, 10] = y[dp.FORE_AFT]
    lo, hi = p[st.ORIFICE_AREA_MIN], p[st.ORIFICE_AREA_MAX]
    w0 = scales[_W_SCALE]
    values[0] = stroke / p[st.MAX_STROKE]
    values[1] = rate / scales[_V_SCALE]
    values[2] = pressure / scales[_P_SCALE]
    values[3] = strut / w0
    values[4] = ground / w0
    values[5] = 2.0 * (area - lo) / (hi - lo) - 1.0
    values[6] = 1.0 - dp.sprung_acceleration(strut, p) / scales[_G]
    values[7] = member[i, _PEAK] / w0
    if obs.shape[1] > 8:  # the wheel's rim speed over the forward speed
        forward = p[dp.HORIZONTAL_SPEED]
        values[8] = y[dp.WHEEL_SPEED] * p[dp.ROLLING_RADIUS] / forward if forward > 0.0 else 0.0
    if sensors is not None:
        key, bias, history, noise = sensors
        read_sensors(values, i, steps[i], key, bias, history, noise)
        # The peak channel is what a controller can compute: the running maximum of the measured ground force.
        if fresh or values[4] > member[i, _SHOWN_PEAK]:
            member[i, _SHOWN_PEAK] = values[4]
        values[7] = member[i, _SHOWN_PEAK]
    if not write_observation(values, obs, i, low, high):
        bad[i] = True
        return 1
    return 0


_step_serial, _step_threaded = compile_step(_step_members)


#: Where each scenario knob lives in the config: ``(group, field)``.
_KNOB_FIELDS = {
    "sink_rate": ("drop", "sink_rate"),
    "sprung_mass": ("drop", "sprung_mass"),
    "lift_ratio": ("drop", "lift_ratio"),
    "friction_coefficient": ("strut", "friction_coefficient"),
    "extended_pressure": ("strut", "extended_pressure"),
    "ambient_temperature": ("drop", "ambient_temperature"),
    "oil_deficit": ("strut", "oil_deficit"),
    "valve_time_constant": ("strut", "valve_time_constant"),
    "horizontal_speed": ("drop", "horizontal_speed"),
}


def _with_knob(config: DropTestConfig, name: str, value: float) -> DropTestConfig:
    """``config`` with one knob set (SI); the dataclasses validate it."""
    if name not in _KNOB_FIELDS:
        raise ValueError(f"unknown scenario option {name!r}; known: {', '.join(_KNOB_FIELDS)}")
    group, field = _KNOB_FIELDS[name]
    return replace(config, **{group: replace(getattr(config, group), **{field: value})})


def observation_scales(config: DropTestConfig, sink_rate_range=None) -> dict:
    """The fixed sensor calibration of the observation (see :class:`DropTestEnv`'s table), in SI.

    ``stroke`` (``strut.max_stroke``, m), ``stroke_rate`` (``v₀``, m/s: the touchdown
    speed at the top of ``sink_rate_range``, or of the config's sink rate, at least
    0.5 m/s), ``gas_pressure`` (``P₀ = M·g/A_a``, Pa) and ``force`` (``W₀ = (M + m)·g``, N).
    """
    sink_rate_range = check_range("sink_rate_range", sink_rate_range)
    top_sink = sink_rate_range[1] if sink_rate_range else config.drop.sink_rate
    return {
        "stroke": config.strut.max_stroke,
        "stroke_rate": max(replace(config.drop, sink_rate=top_sink).touchdown_speed, 0.5),
        "gas_pressure": config.drop.sprung_mass * units.STANDARD_GRAVITY / config.strut.piston_area,
        "force": config.drop.weight,
    }


class DropTestSimulator(Simulator):
    """``N`` drop tests advanced together: the one place wiring physics, reward, observation and termination.

    Arrays (one row per member): ``state`` ``(N, 11)`` in :data:`gear_env.physics.drop.DROP_STATE`
    layout, ``params`` ``(N, p)`` packed by :func:`gear_env.physics.drop.pack_drop`,
    ``command`` ``(N, 1)`` the commanded area held over the last step (m²),
    ``obs`` ``(N, 8)`` float32, ``sensed`` ``(N, 7)`` the SI values of :data:`INFO_KEYS`,
    ``reward``, ``terminated`` and ``steps`` (steps since the member's reset).

    Args:
        num_members: ``N``.
        config: the nominal drop test.
        record: keep each member's trajectory for :meth:`metrics`
            (``40·N·(capacity)`` bytes; grows on demand).
        capacity: recorded steps allotted per member before growing
            (default ``duration/time_step + 1``).
        sink_rate_range, sprung_mass_scale_range, lift_ratio_range,
            friction_coefficient_range, extended_pressure_scale_range: scenario
            randomization (see :class:`DropTestEnv`); ``None`` keeps the config's value.
        bottoming_penalty, bounce_penalty: one-time reward penalties.
    """

    NAME, DEFAULT_CONFIG, STATE = "drop test", presets.F15_DROP_TEST, dp.DROP_STATE
    CONFIG_TYPE = DropTestConfig
    KNOBS, KNOB_RANGES, INFO_KEYS, RECORD, OBS_LOW, OBS_HIGH = KNOBS, KNOB_RANGES, INFO_KEYS, RECORD, OBS_LOW, OBS_HIGH
    # float64 copies for the kernel.
    _low, _high = OBS_LOW.astype(np.float64), OBS_HIGH.astype(np.float64)
    #: What the step kernel takes for the sensors: ``None``, the laboratory drop's are perfect (the in-service
    #: simulator sets the arrays of its :class:`~gear_env.envs.sensors.SensorBank`).
    _sensor_arrays = None

    def __init__(
        self,
        num_members: int,
        config: DropTestConfig = presets.F15_DROP_TEST,
        *,
        sink_rate_range=None,
        sprung_mass_scale_range=None,
        lift_ratio_range=None,
        friction_coefficient_range=None,
        extended_pressure_scale_range=None,
        bottoming_penalty: float = 1.0,
        bounce_penalty: float = 0.5,
        record: bool = True,
        capacity: int | None = None,
    ):
        self.check_config(config)
        bottoming_penalty = check_weight("bottoming_penalty", bottoming_penalty)
        bounce_penalty = check_weight("bounce_penalty", bounce_penalty)
        given = {
            "sink_rate": sink_rate_range,
            "sprung_mass": sprung_mass_scale_range,
            "lift_ratio": lift_ratio_range,
            "friction_coefficient": friction_coefficient_range,
            "extended_pressure": extended_pressure_scale_range,
        }
        self._setup(num_members, config, config, given, record, capacity, config.time_step, config.max_substep)
        n = self.num_members
        self.area_min = config.strut.orifice_area_min
        self.area_max = config.strut.orifice_area_max
        obs_scales = observation_scales(config, self.ranges["sink_rate"])
        hold = math.ceil(SETTLE_HOLD / config.time_step - 1e-9)
        self.scales = np.array(
            [
                obs_scales["stroke_rate"],
                obs_scales["gas_pressure"],
                obs_scales["force"],
                units.STANDARD_GRAVITY,
                metrics.SETTLING_BAND,
                hold,
                bottoming_penalty,
                bounce_penalty,
                config.time_step,
            ]
        )
        self.member = np.zeros((n, 4))
        self.flags = np.zeros((n, 6), dtype=np.int64)
        self._initial_area = float(np.clip(config.strut.orifice_area, self.area_min, self.area_max))

    def pack(self, config: DropTestConfig) -> np.ndarray:
        return dp.pack_drop(config)

    def knob_unit(self, knob: str) -> float:
        # Mass and pressure ranges are factors on the nominal config; options are SI.
        if knob == "sprung_mass":
            return self.config.drop.sprung_mass
        if knob == "extended_pressure":
            return self.config.strut.extended_pressure
        return 1.0

    def with_knob(self, config: DropTestConfig, name: str, value: float) -> DropTestConfig:
        return _with_knob(config, name, value)

    def command_of(self, action):
        """The commanded orifice area (m²), linear in the clipped action."""
        return self.area_min + 0.5 * (action + 1.0) * (self.area_max - self.area_min)

    def _start(self, i: int, config: DropTestConfig) -> None:
        self.state[i] = dp.drop_initial_state(config, self._initial_area)
        self.command[i, 0] = self._initial_area
        self.member[i, _WEIGHT] = config.drop.weight
        self.member[i, _TARGET] = (1.0 - config.drop.lift_ratio) * config.drop.weight

    def _kernel_call(self, mask, fresh):
        step = _step_threaded if self._threaded else _step_serial
        return step, (
            self.state,
            self.params,
            self.command,
            self.dt,
            self.max_substep,
            self.scales,
            self.member,
            self.flags,
            self.steps,
            self.trajectory,
            self.obs,
            self.sensed,
            self.reward,
            self.terminated,
            mask,
            fresh,
            self._bad,
            self._low,
            self._high,
            self._sensor_arrays,
        )

    def _episode_metrics(self, i, time, series):
        """:func:`gear_env.metrics.drop_metrics` of member ``i``'s episode so far."""
        return metrics.drop_metrics(time, *(series[:, k] for k in range(len(RECORD))), self.configs[i])

    # Rendering ------------------------------------------------------------------------------------

    def frame(self, i: int, height: int = 400, width: int = 300) -> np.ndarray:
        """An ``(height, width, 3)`` uint8 picture of member ``i``: masses, strut, ground, ground-force bar.

        The wheel sinks below the ground line by the tire deflection; the strut's
        colour runs from blue (no load) to red (3 W compression); the bar on the
        right is the ground force, full height at 5 W, with a tick at 1 W.
        """
        canvas = Canvas(height, width)
        fill = canvas.fill
        y = self.state[i]
        p = self.params[i]
        strut_force, ground = self.sensed[i, 3], self.sensed[i, 4]
        weight = self.member[i, _WEIGHT]
        max_stroke = p[st.MAX_STROKE]
        ground_y = height - 40
        scale = (height - 80) / (1.2 * max_stroke + 0.45 + max(self.config.drop.drop_height, 0.05))
        wheel = 0.2 * scale
        box = 0.12 * scale
        length = (1.1 * max_stroke - (y[dp.Z1] - y[dp.Z2])) * scale
        cx = width // 2 - 20
        fill(ground_y, ground_y + 3, 0, width, (60, 60, 60))
        wheel_bottom = ground_y + y[dp.Z2] * scale
        fill(wheel_bottom - wheel, wheel_bottom, cx - 0.5 * wheel, cx + 0.5 * wheel, (40, 40, 40))
        colour = load_colour(strut_force / (3.0 * weight))
        strut_bottom = wheel_bottom - wheel
        fill(strut_bottom - length, strut_bottom, cx - 4, cx + 4, colour)
        body_bottom = strut_bottom - length
        fill(body_bottom - box, body_bottom, cx - 1.5 * box, cx + 1.5 * box, (90, 120, 200))
        bar = float(np.clip(ground / (5.0 * weight), 0.0, 1.0)) * (ground_y - 20)
        fill(ground_y - bar, ground_y, width - 40, width - 15, (220, 120, 30))
        tick = ground_y - (ground_y - 20) / 5.0
        fill(tick - 1, tick + 1, width - 45, width - 10, (0, 0, 0))
        return canvas.image


class DropTestEnv(GearEnv):
    """One semi-active drop test, ``gear_env/DropTest-v0``.

    ## Description

    A two-mass drop test of an F-15-like nose-gear oleo-pneumatic strut
    (MODEL.md section 3, after Beachkofski 1999).  The sprung mass ``M`` (the
    airframe's share) and the unsprung mass ``m`` (wheel, axle, piston) fall at the
    sink rate onto a linear tire; the strut between them is a polytropic gas spring,
    an orifice damper, seal friction and end stops.  The agent is the semi-active
    valve: every ``time_step`` (1 ms) it sets the orifice area, which reaches the
    orifice through a first-order valve lag (``strut.valve_time_constant``, 2 ms).
    The goal is the smallest peak ground force: the passive orifice of the preset
    peaks at about 2.96 W, the physical floor (:func:`gear_env.metrics.ideal_peak_force`)
    is about 2.03 W.

    Physics, integration and figures of merit are the package's own
    (:func:`gear_env.physics.drop.drop_forces`, :func:`gear_env.physics.integrate.advance_members`,
    :func:`gear_env.metrics.drop_metrics`): a constant action given in float64 reproduces
    :func:`gear_env.simulate.drop_test` with the constant schedule of its area
    (``orifice=lambda t, s: area``) exactly (a float32 action is the float32 nearest it: the orifice area moves
    by a part in 10⁸).  A fixed ``orifice=area`` has no valve, so it is the same run only where the valve
    starts at that area (``strut.orifice_area``) or has no lag.

    :class:`DropTestSimulator` is the batched core (state, reward, observation,
    termination); :class:`DropTestEnv` is one drop, :class:`DropTestVectorEnv`
    runs ``num_envs`` drops in one integrator call.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``, linear in orifice area:

    | Num | Action | Min (-1) | Max (+1) |
    |-----|--------|----------|----------|
    | 0 | commanded orifice area (m²) | ``strut.orifice_area_min`` (1.29e-5) | ``strut.orifice_area_max`` (2.58e-4) |

    (The preset's 0.02 in² and 0.4 in².)

    Actions outside ``[-1, 1]`` are clipped.  A NaN or infinite action raises
    ``ValueError`` and leaves the environment exactly as it was.

    ## Observation Space

    ``Box(low, high, (8,), float32)``: what sensors on a real gear give, scaled to
    order one and clipped to the bounds.  ``W₀``, ``P₀`` and ``v₀`` are fixed per
    environment (sensor calibration to the nominal ``config``): ``W₀ = (M + m)·g``,
    ``P₀ = M·g/A_a`` (the static gas pressure without lift), ``v₀`` the touchdown
    speed at the top of the sink-rate range (at least 0.5 m/s).

    | Num | Observation | Unit before scaling | Min | Max |
    |-----|-------------|---------------------|-----|-----|
    | 0 | stroke / ``strut.max_stroke`` (stroke transducer) | m | -0.5 | 1.5 |
    | 1 | stroke rate / ``v₀`` | m/s | -3 | 3 |
    | 2 | gas pressure / ``P₀`` (pressure transducer) | Pa | 0 | 5 |
    | 3 | strut force / ``W₀`` (strut load cell) | N | -5 | 10 |
    | 4 | ground force / ``W₀`` (tire load cell / force plate) | N | 0 | 10 |
    | 5 | orifice area acting now, scaled like the action | m² | -1 | 1 |
    | 6 | airframe load factor ``1 − z̈₁/g`` (accelerometer on the sprung mass) | - | -5 | 10 |
    | 7 | peak ground force so far / ``W₀`` (makes the reward Markov at the nominal weight) | N | 0 | 10 |

    ## Rewards

    With ``W = (M + m)·g`` of the episode's drop and ``P_k`` the largest ground
    force seen up to step ``k``, every step gives ``−(P_k − P_{k−1})/W``, so the
    undiscounted return is ``−peak ground force / W``: exactly the figure the
    gear is sized for, with credit given on the step that raises it.  Two
    one-time penalties add to it:

    * ``−bottoming_penalty`` (1.0) the first time the stroke passes
      ``strut.max_stroke``: a real strut bottoming hits metal, a structural load
      the stiff stop model of this core represents only roughly; without the
      penalty a policy could lean on that chosen stop.
    * ``−bounce_penalty`` (0.5) the first time the tire leaves the ground after
      first contact: a bounce loses braking and steering and brings a second
      impact, which the peak force alone would not punish.  With lift equal to
      the weight (FAR 25.473) the rebound usually lifts the wheel off whatever the
      valve does, so there it is a near-constant offset.

    These are the ``bottomed`` and ``bounced`` flags of ``info["metrics"]``.

    ## Starting State

    The tire ``drop.drop_height`` above the ground, both masses at the sink rate,
    the strut on its extension stop holding the preload
    (:func:`gear_env.physics.drop.drop_initial_state`), the valve at
    ``strut.orifice_area`` clipped into ``[orifice_area_min, orifice_area_max]``.
    With randomization, the scenario knobs are drawn uniformly from their ranges
    with ``np_random`` at every reset.

    ## Episode End

    * Termination: the drop has settled.  After first contact and the end of the
      first compression, the ground force stays within ``±SETTLING_BAND·W`` of its
      static value ``(1 − λ)·W`` and ``|stroke rate| ≤ SETTLING_BAND·v₀`` for
      :data:`SETTLE_HOLD` (0.1 s) in a row (``SETTLING_BAND`` is
      :data:`gear_env.metrics.SETTLING_BAND`, 5 %).
    * Truncation: only by the registered ``max_episode_steps`` (1500 steps, the
      default preset's ``duration`` at 1 ms) through Gymnasium's ``TimeLimit``; a
      ``config`` of another duration wants ``gym.make(..., max_episode_steps=n)``
      with its own ``n = duration / time_step``;
      :class:`DropTestEnv` itself never truncates, :class:`DropTestVectorEnv`
      truncates itself at its ``max_episode_steps``.
    * A non-finite state raises ``FloatingPointError`` naming the state; no NaN
      observation is ever returned.

    ## Information

    Every ``reset`` and ``step``, SI: ``time`` (s), ``stroke`` (m), ``stroke_rate``
    (m/s), ``strut_force`` (N), ``ground_force`` (N), ``orifice_area`` (m²),
    ``gas_pressure`` (Pa).  On a terminating step, and on every step at or after
    ``config.duration``, also ``metrics``: :func:`gear_env.metrics.drop_metrics`
    of the episode so far (the environment records stroke, stroke rate, strut and
    ground force and tire deflection every step).

    ## Arguments

    ```python
    import gymnasium as gym
    import gear_env

    env = gym.make("gear_env/DropTest-v0", sink_rate_range=(2.4, 3.7), lift_ratio_range=(0.0, 1.0))
    obs, info = env.reset(seed=0, options={"sink_rate": 3.0})
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = gym.make_vec("gear_env/DropTest-v0", num_envs=1024)  # DropTestVectorEnv, self-truncating
    ```

    * ``config``: a :class:`gear_env.params.DropTestConfig`, default
      :data:`gear_env.presets.F15_DROP_TEST`.
    * ``render_mode``: ``None``, ``"rgb_array"`` or ``"human"``.
    * Scenario randomization, each ``None`` (default: the config's value) or a
      ``(low, high)`` pair drawn uniformly at every reset:
      ``sink_rate_range`` (m/s), ``sprung_mass_scale_range`` (factor on
      ``drop.sprung_mass``), ``lift_ratio_range`` (-), ``friction_coefficient_range``
      (-), ``extended_pressure_scale_range`` (factor on ``strut.extended_pressure``).
      Every corner of the box must give a valid config (checked at construction).
    * ``bottoming_penalty``, ``bounce_penalty``: the one-time penalties above.
    * ``reset(options=...)`` pins knobs for one episode in absolute SI values:
      ``sink_rate`` (m/s), ``sprung_mass`` (kg), ``lift_ratio``,
      ``friction_coefficient``, ``extended_pressure`` (Pa).  An unknown key or a
      value that is not finite or that the config dataclasses reject raises
      ``ValueError`` naming the key.

    ## Version History

    * v0: initial version.
    * v1 (``gear_env/DropTest-v1``, :class:`DropTestInServiceEnv`): the in-service plant and sensors (v0
      unchanged beside it).

    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    Simulator = DropTestSimulator


class DropTestVectorEnv(GearVectorEnv):
    """``num_envs`` drop tests stepped by one batched integrator call; Gymnasium 1.x vector conventions.

    Same spaces, reward, termination and info as :class:`DropTestEnv` (one row
    per sub-environment; ``info`` as a dict of arrays with ``_key`` masks,
    ``info["metrics"]`` for the sub-environments whose episode ended this step).
    Sub-environment ``i`` reset with ``seed=s`` draws exactly as
    ``DropTestEnv.reset(seed=s + i)``, so the batch equals ``num_envs`` single
    environments with those seeds.

    Args:
        num_envs: number of sub-environments.
        config, sink_rate_range, ..., bounce_penalty: as :class:`DropTestEnv`.
        max_episode_steps: the environment truncates itself after this many
            steps (``make_vec`` adds no ``TimeLimit`` to a vector entry point);
            default ``config.duration / config.time_step``, but ``gym.make_vec``
            passes the registered 1500 unless given another: a ``config`` of
            another duration wants its own ``max_episode_steps``.
        autoreset_mode: ``NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``
            (reset with ``options={"reset_mask": mask}``).
        record_metrics: record trajectories for ``info["metrics"]`` (costs
            ``40·num_envs·(max_episode_steps + 1)`` bytes, 246 MB at 4096).
        render_mode: ``None`` or ``"rgb_array"`` (a tuple of frames).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50, "autoreset_mode": AutoresetMode.NEXT_STEP}
    Simulator = DropTestSimulator


# In service: DropTest-v1 ------------------------------------------------------------------------------

#: The in-service scenario knobs (MODEL.md 8.3–8.5), beside v0's.
IN_SERVICE_KNOBS = KNOBS + ("ambient_temperature", "oil_deficit", "valve_time_constant", "horizontal_speed")
IN_SERVICE_KNOB_RANGES = {
    **KNOB_RANGES,
    "ambient_temperature": "ambient_temperature_range",
    "oil_deficit": "oil_deficit_fraction_range",
    "valve_time_constant": "valve_time_constant_range",
    "horizontal_speed": "horizontal_speed_range",
}
#: v0's observation and the wheel's rim speed over the forward speed, ``ω·R/V_x``.
IN_SERVICE_OBSERVATION = OBSERVATION + ("wheel_speed",)
IN_SERVICE_OBS_LOW = np.append(OBS_LOW, np.float32(-0.5))
IN_SERVICE_OBS_HIGH = np.append(OBS_HIGH, np.float32(1.5))
#: v0's ``info`` and the in-service states and drag (SI).
IN_SERVICE_INFO_KEYS = INFO_KEYS + ("gas_temperature", "wheel_speed", "drag_force", "fore_aft_deflection")
#: v0's recorded columns and :data:`gear_env.metrics.IN_SERVICE_SERIES`, in the kernel's order.
IN_SERVICE_RECORD = RECORD + metrics.IN_SERVICE_SERIES

#: The sensors of MODEL.md 8.6, in the observation's scaled units: white noise ``σ`` and per-episode bias
#: half-width ``b`` per channel (the peak channel is computed from the measured ground force, so has none of
#: its own), one control step late.
IN_SERVICE_SENSORS = SensorModel(
    noise=(0.001, 0.01, 0.0025, 0.005, 0.005, 0.01, 0.02, 0.0, 0.005),
    bias=(0.002, 0.0, 0.005, 0.01, 0.01, 0.0, 0.02, 0.0, 0.0),
    delay=1,
)


@dataclass(frozen=True)
class InServiceEpisode:
    """One in-service drop: its config and what its sensors drew at reset (a noise key and the biases)."""

    config: DropTestConfig
    sensor_key: int
    sensor_bias: tuple


class DropTestInServiceSimulator(DropTestSimulator):
    """``N`` in-service drops (``DropTest-v1``): the v0 core on the in-service plant, seen through sensors.

    As :class:`DropTestSimulator`, plus the in-service knobs' ranges (``ambient_temperature_range`` in K,
    ``oil_deficit_fraction_range`` a fraction of ``strut.extended_volume``, ``valve_time_constant_range`` in s,
    ``horizontal_speed_range`` in m/s) and the sensors: ``sensors`` (a :class:`SensorModel` of 9 channels,
    default :data:`IN_SERVICE_SENSORS`), scaled by ``sensor_noise_scale`` and ``sensor_bias_scale`` (0 switches
    them off) and delayed by ``sensor_delay`` steps (default: the model's).
    """

    NAME, DEFAULT_CONFIG = "in-service drop test", presets.F15_IN_SERVICE_DROP
    KNOBS, KNOB_RANGES = IN_SERVICE_KNOBS, IN_SERVICE_KNOB_RANGES
    INFO_KEYS, RECORD = IN_SERVICE_INFO_KEYS, IN_SERVICE_RECORD
    OBS_LOW, OBS_HIGH = IN_SERVICE_OBS_LOW, IN_SERVICE_OBS_HIGH
    _low, _high = IN_SERVICE_OBS_LOW.astype(np.float64), IN_SERVICE_OBS_HIGH.astype(np.float64)

    def __init__(
        self,
        num_members: int,
        config: DropTestConfig = presets.F15_IN_SERVICE_DROP,
        *,
        ambient_temperature_range=None,
        oil_deficit_fraction_range=None,
        valve_time_constant_range=None,
        horizontal_speed_range=None,
        sensors: SensorModel = IN_SERVICE_SENSORS,
        sensor_noise_scale: float = 1.0,
        sensor_bias_scale: float = 1.0,
        sensor_delay: int | None = None,
        **v0_options,
    ):
        if not isinstance(sensors, SensorModel) or sensors.num_channels != len(IN_SERVICE_OBSERVATION):
            raise ValueError(
                f"sensors must be a SensorModel of {len(IN_SERVICE_OBSERVATION)} channels, got {sensors!r}"
            )
        self.sensors = sensors.scaled(sensor_noise_scale, sensor_bias_scale, sensor_delay)
        # A delay of the whole episode shows nothing but the first reading, and its delay line (N·(d + 1)
        # rows) would be allocated for nothing: 10**12 steps was a MemoryError.
        episode_steps = self.duration_steps_for(self.check_config(config))
        if self.sensors.delay >= episode_steps:
            raise ValueError(
                f"sensor_delay must be shorter than the episode ({episode_steps} steps of {config.time_step} s), "
                f"got {self.sensors.delay}"
            )
        self._in_service_ranges = {
            "ambient_temperature": ambient_temperature_range,
            "oil_deficit": oil_deficit_fraction_range,
            "valve_time_constant": valve_time_constant_range,
            "horizontal_speed": horizontal_speed_range,
        }
        super().__init__(num_members, config, **v0_options)
        self._bank = bank = SensorBank(self.sensors, self.num_members)
        # What the step kernel takes, fixed for the simulator's life: asking the model at each step cost 0.1-0.3 us
        # of a single environment's step.
        self._sensor_arrays = None if self.sensors.is_ideal else (bank.key, bank.bias, bank.history, bank.noise)

    def _setup(self, num_members, config, nominal, given_ranges, *args):
        super()._setup(num_members, config, nominal, {**given_ranges, **self._in_service_ranges}, *args)

    def knob_unit(self, knob: str) -> float:
        if knob == "oil_deficit":  # a fraction of the gas volume at full extension
            return self.config.strut.extended_volume
        return super().knob_unit(knob)

    def scenario(self, rng, options=None) -> InServiceEpisode:
        """The drop (as v0, with the in-service knobs), then its sensors' draws, all from ``rng``."""
        config = super().scenario(rng, options)
        return InServiceEpisode(config, *self.sensors.draw(rng))

    @staticmethod
    def config_of(episode) -> DropTestConfig:
        return episode.config if isinstance(episode, InServiceEpisode) else episode

    def pack(self, episode) -> np.ndarray:
        return super().pack(self.config_of(episode))

    def _start(self, i: int, episode) -> None:
        super()._start(i, self.config_of(episode))
        if isinstance(episode, InServiceEpisode):
            self._bank.start(i, episode.sensor_key, episode.sensor_bias)

    def _episode_metrics(self, i, time, series):
        """:func:`gear_env.metrics.drop_metrics` with the in-service figures of member ``i``'s episode so far."""
        config = self.config_of(self.configs[i])
        extra = len(RECORD)
        in_service = {name: series[:, extra + k] for k, name in enumerate(metrics.IN_SERVICE_SERIES)}
        return metrics.drop_metrics(
            time, *(series[:, k] for k in range(extra)), config, in_service if config.in_service else None
        )


class DropTestInServiceEnv(DropTestEnv):
    """One in-service drop test, ``gear_env/DropTest-v1``.

    ## Description

    The strut of :class:`DropTestEnv` on the aircraft (MODEL.md section 8), by
    default on :data:`gear_env.presets.F15_IN_SERVICE_DROP` (10 ft/s, no lift, at
    60 m/s forward speed on a 15 °C day).  The plant adds a check-valve rebound
    orifice, gas that exchanges heat with the wall (the paper's variable exponent),
    the day's temperature and the servicing state of the charge, a valve rate
    limit, and a wheel that touches down not rotating: spin-up drag, the axle's
    fore-aft spring-back and the friction that drag loads the bearings with.
    :class:`DropTestInServiceVectorEnv` runs ``num_envs`` of them over
    :class:`DropTestInServiceSimulator`.

    ## Action Space, Rewards, Episode End

    As :class:`DropTestEnv`'s (``gear_env/DropTest-v0``).

    ## Starting State

    As :class:`DropTestEnv`'s, and each reset also draws the episode's sensor noise key and per-channel biases
    from ``np_random`` (:meth:`gear_env.envs.sensors.SensorModel.draw`).

    ## Observation Space

    ``Box(low, high, (9,), float32)``. The controller sees the plant through sensors (MODEL.md 8.6,
    :mod:`gear_env.envs.sensors`): every channel one control step late, with white
    noise and a per-episode bias in its scaled units, drawn from ``np_random``
    (the same seed gives the same episode); reward, ``info`` and metrics use the
    true signals.

    | Num | Observation | Unit before scaling | Min | Max | noise σ | bias b |
    |-----|-------------|---------------------|-----|-----|---------|--------|
    | 0 | stroke / ``s_max`` | m | -0.5 | 1.5 | 0.001 | 0.002 |
    | 1 | stroke rate / ``v₀`` | m/s | -3 | 3 | 0.01 | 0 |
    | 2 | gas pressure / ``P₀`` | Pa | 0 | 5 | 0.0025 | 0.005 |
    | 3 | strut force / ``W₀`` | N | -5 | 10 | 0.005 | 0.01 |
    | 4 | ground force / ``W₀`` | N | 0 | 10 | 0.005 | 0.01 |
    | 5 | orifice area acting now, scaled like the action | m² | -1 | 1 | 0.01 | 0 |
    | 6 | airframe load factor ``1 − z̈₁/g`` | - | -5 | 10 | 0.02 | 0.02 |
    | 7 | peak of the *measured* ground force so far / ``W₀`` | N | 0 | 10 | - | - |
    | 8 | wheel rim speed over forward speed ``ω·R/V_x`` | - | -0.5 | 1.5 | 0.005 | 0 |

    A controller designed for v0 reads the first eight channels
    (:meth:`baselines.controller.Controller.act`).  With every section-8 field at
    its default and the sensors off, v1 gives v0's episodes exactly.

    ## Information

    v0's keys, and ``gas_temperature`` (K), ``wheel_speed`` (rad/s),
    ``drag_force`` (N) and ``fore_aft_deflection`` (m); ``info["metrics"]`` adds
    ``peak_drag_force`` (N, and ``_W``), ``spin_up_time`` (s),
    ``peak_fore_aft_deflection`` (m), ``peak_gas_temperature`` (K) and
    ``effective_exponent``.

    ## Arguments

    ```python
    import gymnasium as gym
    import gear_env

    env = gym.make("gear_env/DropTest-v1", ambient_temperature_range=(233.15, 323.15))
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    print(info["gas_temperature"], info["wheel_speed"], info["drag_force"])

    envs = gym.make_vec("gear_env/DropTest-v1", num_envs=1024, sensor_noise_scale=0.0)
    ```

    Every argument of :class:`DropTestEnv`, with ``config`` defaulting to
    :data:`gear_env.presets.F15_IN_SERVICE_DROP`, and:

    * ``ambient_temperature_range`` (K), ``oil_deficit_fraction_range``
      (fraction of ``strut.extended_volume``), ``valve_time_constant_range`` (s),
      ``horizontal_speed_range`` (m/s): in-service randomization, ``None`` or ``(low, high)``;
    * ``sensors`` (a :class:`gear_env.envs.sensors.SensorModel`, default :data:`IN_SERVICE_SENSORS`),
      ``sensor_noise_scale``, ``sensor_bias_scale`` (0 switches them off),
      ``sensor_delay`` (steps).
    * ``reset(options=...)`` also pins ``ambient_temperature`` (K), ``oil_deficit``
      (m³), ``valve_time_constant`` (s), ``horizontal_speed`` (m/s).
    """

    Simulator = DropTestInServiceSimulator


class DropTestInServiceVectorEnv(DropTestVectorEnv):
    """``num_envs`` in-service drop tests in one batched call; as :class:`DropTestVectorEnv` over the v1 core.

    Its recorded trajectories have eleven columns (:data:`IN_SERVICE_RECORD`), so ``record_metrics`` costs
    ``88·num_envs·(max_episode_steps + 1)`` bytes, 541 MB at 4096.
    """

    Simulator = DropTestInServiceSimulator
