"""Semi-active landing-gear drop test as Gymnasium environments.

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
(:func:`gear_env.physics.drop.drop_forces`, :func:`gear_env.physics.integrate.advance`,
:func:`gear_env.metrics.drop_metrics`): a constant action reproduces
:func:`gear_env.simulate.drop_test` with the same fixed orifice exactly.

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
| 7 | peak ground force so far / ``W₀`` (makes the reward Markov) | N | 0 | 10 |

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
* Truncation: only by the registered ``max_episode_steps`` (1500 steps =
  ``config.duration`` at 1 ms) through Gymnasium's ``TimeLimit``;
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
"""

import math
import numbers
from dataclasses import replace
from itertools import product

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from gear_env import metrics, presets, units
from gear_env._jit import kernel, threaded_kernel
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

#: Names of the observation entries (see the module's table).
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
# float64 copies for the kernel (numba freezes global arrays as constants).
_LOW = OBS_LOW.astype(np.float64)
_HIGH = OBS_HIGH.astype(np.float64)

#: Keys of ``info`` on every step (SI), in the order of the core's ``sensed`` columns.
INFO_KEYS = ("time", "stroke", "stroke_rate", "strut_force", "ground_force", "orifice_area", "gas_pressure")
#: Columns of the recorded trajectory, what :func:`gear_env.metrics.drop_metrics` needs.
RECORD = ("stroke", "stroke_rate", "strut_force", "ground_force", "tire_deflection")

# Per-member floats and flags of the core (column indices).
_WEIGHT, _TARGET, _PEAK = range(3)
_CONTACT, _RISING, _COMPRESSED, _BOTTOMED, _BOUNCED, _SETTLED_FOR = range(6)
# Environment-wide constants passed to the kernel.
_V_SCALE, _P_SCALE, _W_SCALE, _G, _BAND, _HOLD, _BOTTOM_PENALTY, _BOUNCE_PENALTY, _DT = range(9)


def _update_members(
    state, params, command, scales, member, flags, steps, record, obs, sensed, reward, terminated, active, fresh, bad
):
    """Sense, reward and terminate the active members after a step (or a reset, ``fresh``).

    Marks ``bad[i]`` where the state (checked before anything is written) or an
    observation is not finite; returns the number of such members.
    """
    n, size = state.shape
    chunks = min(n, 64)
    failures = 0
    # Chunks so that each thread allocates its scratch once, not once per member.
    for chunk in numba.prange(chunks):
        deriv = np.empty(size)
        values = np.empty(obs.shape[1])
        for i in range(chunk * n // chunks, (chunk + 1) * n // chunks):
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
                active,
                fresh,
                bad,
                deriv,
                values,
            )
    return failures


@kernel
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
    active,
    fresh,
    bad,
    deriv,
    values,
):
    bad[i] = False
    if not active[i]:
        return 0
    for j in range(state.shape[1]):
        if not np.isfinite(state[i, j]):
            bad[i] = True
            return 1
    y, p, u = state[i], params[i], command[i]
    stroke, rate, gas, hydraulic, friction, stop, ground = dp.drop_forces(y, p, u)
    strut = gas + hydraulic + friction + stop
    area = dp.valve_area(y, p, u)
    dp.drop_derivatives(y, p, u, deriv)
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
    if record.shape[0] > 0:
        k = steps[i]
        record[k, i, 0] = stroke
        record[k, i, 1] = rate
        record[k, i, 2] = strut
        record[k, i, 3] = ground
        record[k, i, 4] = y[dp.Z2]
    pressure = gas / p[st.PISTON_AREA]
    sensed[i, 0] = steps[i] * scales[_DT]
    sensed[i, 1] = stroke
    sensed[i, 2] = rate
    sensed[i, 3] = strut
    sensed[i, 4] = ground
    sensed[i, 5] = area
    sensed[i, 6] = pressure
    lo, hi = p[st.ORIFICE_AREA_MIN], p[st.ORIFICE_AREA_MAX]
    w0 = scales[_W_SCALE]
    values[0] = stroke / p[st.MAX_STROKE]
    values[1] = rate / scales[_V_SCALE]
    values[2] = pressure / scales[_P_SCALE]
    values[3] = strut / w0
    values[4] = ground / w0
    values[5] = 2.0 * (area - lo) / (hi - lo) - 1.0
    values[6] = 1.0 - deriv[dp.V1] / scales[_G]
    values[7] = member[i, _PEAK] / w0
    for k in range(obs.shape[1]):
        if not np.isfinite(values[k]):
            bad[i] = True
            return 1
    for k in range(obs.shape[1]):
        # Clipped in float64 to bounds exact in float32, so the cast stays inside the space.
        obs[i, k] = min(max(values[k], _LOW[k]), _HIGH[k])
    return 0


# One source, two compilations, as the integrator: serial for small batches, threaded for large ones.
_update_serial = kernel(_update_members)
_update_threaded = threaded_kernel(_update_members)


def _check_range(name, value):
    if value is None:
        return None
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be None or a (low, high) pair of numbers, got {value!r}") from error
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise ValueError(f"{name} must be a finite (low, high) pair with low <= high, got {value!r}")
    return low, high


def _with_knob(config: DropTestConfig, name: str, value: float) -> DropTestConfig:
    """``config`` with one knob set (SI); the dataclasses validate it."""
    if name == "sink_rate":
        return replace(config, drop=replace(config.drop, sink_rate=value))
    if name == "sprung_mass":
        return replace(config, drop=replace(config.drop, sprung_mass=value))
    if name == "lift_ratio":
        return replace(config, drop=replace(config.drop, lift_ratio=value))
    if name == "friction_coefficient":
        return replace(config, strut=replace(config.strut, friction_coefficient=value))
    if name == "extended_pressure":
        return replace(config, strut=replace(config.strut, extended_pressure=value))
    raise ValueError(f"unknown scenario option {name!r}; known: {', '.join(KNOBS)}")


class DropTestSimulator:
    """``N`` drop tests advanced together: the one place wiring physics, reward, observation and termination.

    Arrays (one row per member): ``state`` ``(N, 6)`` in :data:`gear_env.physics.drop.DROP_STATE`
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
            randomization (see the module docs); ``None`` keeps the config's value.
        bottoming_penalty, bounce_penalty: one-time reward penalties.
    """

    def __init__(
        self,
        num_members: int,
        config: DropTestConfig = presets.F15_DROP_TEST,
        *,
        record: bool = True,
        capacity: int | None = None,
        sink_rate_range=None,
        sprung_mass_scale_range=None,
        lift_ratio_range=None,
        friction_coefficient_range=None,
        extended_pressure_scale_range=None,
        bottoming_penalty: float = 1.0,
        bounce_penalty: float = 0.5,
    ):
        if not isinstance(config, DropTestConfig):
            raise ValueError(f"config must be a DropTestConfig, got {config!r}")
        if isinstance(num_members, bool) or not isinstance(num_members, numbers.Integral) or num_members < 1:
            raise ValueError(f"num_members must be a positive integer, got {num_members!r}")
        for name, value in (("bottoming_penalty", bottoming_penalty), ("bounce_penalty", bounce_penalty)):
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")
        given = {
            "sink_rate": sink_rate_range,
            "sprung_mass": sprung_mass_scale_range,
            "lift_ratio": lift_ratio_range,
            "friction_coefficient": friction_coefficient_range,
            "extended_pressure": extended_pressure_scale_range,
        }
        self.config = config
        self.ranges = {knob: _check_range(KNOB_RANGES[knob], value) for knob, value in given.items()}
        self._check_corners()
        self.num_members = n = int(num_members)
        self.dt = config.time_step
        self.max_substep = config.max_substep
        self.duration_steps = int(round(config.duration / config.time_step))
        self.area_min = config.strut.orifice_area_min
        self.area_max = config.strut.orifice_area_max
        top_sink = self.ranges["sink_rate"][1] if self.ranges["sink_rate"] else config.drop.sink_rate
        v_scale = max(replace(config.drop, sink_rate=top_sink).touchdown_speed, 0.5)
        static_pressure = config.drop.sprung_mass * units.STANDARD_GRAVITY / config.strut.piston_area
        hold = math.ceil(SETTLE_HOLD / config.time_step - 1e-9)
        self.scales = np.array(
            [
                v_scale,
                static_pressure,
                config.drop.weight,
                units.STANDARD_GRAVITY,
                metrics.SETTLING_BAND,
                hold,
                bottoming_penalty,
                bounce_penalty,
                config.time_step,
            ]
        )
        self._nominal_params = dp.pack_drop(config)
        self.state = np.zeros((n, len(dp.DROP_STATE)))
        self.params = np.tile(self._nominal_params, (n, 1))
        self.command = np.zeros((n, 1))
        self.member = np.zeros((n, 3))
        self.flags = np.zeros((n, 6), dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.obs = np.zeros((n, len(OBSERVATION)), dtype=np.float32)
        self.sensed = np.zeros((n, len(INFO_KEYS)))
        self.reward = np.zeros(n)
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.configs = [config] * n
        self.record = record
        capacity = self.duration_steps + 1 if capacity is None else int(capacity)
        self.trajectory = np.zeros((capacity if record else 0, n, len(RECORD)))
        self._all = np.ones(n, dtype=np.bool_)
        self._none = np.zeros(n, dtype=np.bool_)
        self._bad = np.zeros(n, dtype=np.bool_)
        self._initial_area = float(np.clip(config.strut.orifice_area, self.area_min, self.area_max))
        # Chosen once, not per step: the single environment calls the serial kernel directly.
        self._threaded = n >= integrate.THREADED_MIN_BATCH

    def _check_corners(self):
        # Every constraint between knobs (preload below the static load) is monotone, so the box's corners suffice.
        axes = [
            [(knob, value) for value in self.ranges[knob]] if self.ranges[knob] else [(knob, None)] for knob in KNOBS
        ]
        for corner in product(*axes):
            values = dict(corner)
            try:
                self._build(values)
            except ValueError as error:
                names = ", ".join(KNOB_RANGES[k] for k, v in values.items() if v is not None)
                raise ValueError(f"scenario ranges ({names}) admit an invalid config at {values}: {error}") from error

    def _build(self, draws: dict) -> DropTestConfig:
        """The config of drawn knob values (a factor for mass and pressure, else SI; ``None`` keeps it)."""
        config = self.config
        for knob in KNOBS:
            value = draws.get(knob)
            if value is None:
                continue
            if knob == "sprung_mass":
                value = value * self.config.drop.sprung_mass
            elif knob == "extended_pressure":
                value = value * self.config.strut.extended_pressure
            config = _with_knob(config, knob, value)
        return config

    def scenario(self, rng: np.random.Generator, options: dict | None = None) -> DropTestConfig:
        """Draw one member's config: every randomized knob from ``rng`` (always all, in :data:`KNOBS`
        order, so pinning one does not shift the others' draws), then the pins of ``options``."""
        draws = {knob: float(rng.uniform(*bounds)) for knob, bounds in self.ranges.items() if bounds is not None}
        config = self._build(draws) if draws else self.config
        for key, value in (options or {}).items():
            if key not in KNOBS:
                raise ValueError(f"unknown reset option {key!r}; known: {', '.join(KNOBS)}")
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                raise ValueError(f"reset option {key!r} must be a finite number, got {value!r}")
            try:
                config = _with_knob(config, key, float(value))
            except ValueError as error:
                raise ValueError(f"reset option {key!r}={value!r} gives an invalid drop test: {error}") from error
        return config

    def reset_members(self, mask: np.ndarray, configs) -> None:
        """Start the masked members' drops with ``configs`` (one per masked member, in order)."""
        index = np.flatnonzero(mask)
        for i, config in zip(index, configs, strict=True):
            if config is not self.configs[i]:
                self.params[i] = self._nominal_params if config is self.config else dp.pack_drop(config)
                self.configs[i] = config
            self.state[i] = dp.drop_initial_state(config, self._initial_area)
            self.command[i, 0] = self._initial_area
            self.member[i, _WEIGHT] = config.drop.weight
            self.member[i, _TARGET] = (1.0 - config.drop.lift_ratio) * config.drop.weight
        self._update(mask, fresh=True)

    def set_command(self, actions: np.ndarray, mask: np.ndarray | None = None) -> None:
        """Map actions ``(N,)`` in ``[-1, 1]`` (clipped) to commanded areas; raise on NaN/inf before any change."""
        if not np.isfinite(actions).all():
            bad = np.flatnonzero(~np.isfinite(actions))
            raise ValueError(f"action must be finite, got {actions[bad].tolist()} for member(s) {bad.tolist()}")
        area = self.area_min + 0.5 * (np.clip(actions, -1.0, 1.0) + 1.0) * (self.area_max - self.area_min)
        if mask is None:
            self.command[:, 0] = area
        else:
            self.command[mask, 0] = area[mask]

    def set_command_one(self, value: float) -> None:
        """:meth:`set_command` for a single member without array work (same arithmetic, bit for bit)."""
        if not math.isfinite(value):
            raise ValueError(f"action must be finite, got {value!r}")
        self.command[0, 0] = self.area_min + 0.5 * (min(max(value, -1.0), 1.0) + 1.0) * (self.area_max - self.area_min)

    def step(self, mask: np.ndarray | None = None) -> None:
        """Advance the masked members (all by default) one ``time_step`` with the held commands."""
        if mask is None:
            advance = integrate.advance_threaded if self._threaded else integrate.advance_serial
            advance(integrate.DROP_TEST, self.state, self.params, self.command, self.dt, self.max_substep)
            mask = self._all
        else:
            index = np.flatnonzero(mask)
            if index.size:
                sub = self.state[index]
                integrate.advance(
                    integrate.DROP_TEST, sub, self.params[index], self.command[index], self.dt, self.max_substep
                )
                self.state[index] = sub
        top = self.steps[0] if self.num_members == 1 else self.steps.max()
        if self.record and top + 1 >= self.trajectory.shape[0]:
            grown = np.zeros((2 * self.trajectory.shape[0],) + self.trajectory.shape[1:])
            grown[: self.trajectory.shape[0]] = self.trajectory
            self.trajectory = grown
        self._update(mask, fresh=False)

    def _update(self, mask, fresh):
        update = _update_threaded if self._threaded else _update_serial
        failures = update(
            self.state,
            self.params,
            self.command,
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
        )
        if failures:
            bad = int(np.flatnonzero(self._bad)[0])
            named = ", ".join(f"{k}={v!r}" for k, v in zip(dp.DROP_STATE, self.state[bad].tolist(), strict=True))
            raise FloatingPointError(
                f"drop test member {bad}: the integration produced a non-finite state ({named}) "
                f"at t={(self.steps[bad] + (not fresh)) * self.dt:.6g} s; reset the environment"
            )

    def metrics(self, i: int) -> dict:
        """:func:`gear_env.metrics.drop_metrics` of member ``i``'s episode so far."""
        if not self.record:
            raise RuntimeError("this simulator does not record trajectories (record=False)")
        end = int(self.steps[i]) + 1
        series = self.trajectory[:end, i]
        time = np.arange(end) * self.dt
        return metrics.drop_metrics(time, *(series[:, k] for k in range(len(RECORD))), self.configs[i])

    def info(self, i: int) -> dict:
        """The SI ``info`` of member ``i`` (:data:`INFO_KEYS`)."""
        return dict(zip(INFO_KEYS, self.sensed[i].tolist(), strict=True))

    # Rendering ------------------------------------------------------------------------------------

    def frame(self, i: int, height: int = 400, width: int = 300) -> np.ndarray:
        """An ``(height, width, 3)`` uint8 picture of member ``i``: masses, strut, ground, ground-force bar.

        The wheel sinks below the ground line by the tire deflection; the strut's
        colour runs from blue (no load) to red (3 W compression); the bar on the
        right is the ground force, full height at 5 W, with a tick at 1 W.
        """
        image = np.full((height, width, 3), 255, dtype=np.uint8)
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

        def fill(top, bottom, left, right, colour):
            top, bottom = int(np.clip(round(top), 0, height)), int(np.clip(round(bottom), 0, height))
            left, right = int(np.clip(round(left), 0, width)), int(np.clip(round(right), 0, width))
            if bottom > top and right > left:
                image[top:bottom, left:right] = colour

        fill(ground_y, ground_y + 3, 0, width, (60, 60, 60))
        wheel_bottom = ground_y + y[dp.Z2] * scale
        fill(wheel_bottom - wheel, wheel_bottom, cx - 0.5 * wheel, cx + 0.5 * wheel, (40, 40, 40))
        load = float(np.clip(strut_force / (3.0 * weight), 0.0, 1.0))
        colour = (int(255 * load), 40, int(255 * (1.0 - load)))
        strut_bottom = wheel_bottom - wheel
        fill(strut_bottom - length, strut_bottom, cx - 4, cx + 4, colour)
        body_bottom = strut_bottom - length
        fill(body_bottom - box, body_bottom, cx - 1.5 * box, cx + 1.5 * box, (90, 120, 200))
        bar = float(np.clip(ground / (5.0 * weight), 0.0, 1.0)) * (ground_y - 20)
        fill(ground_y - bar, ground_y, width - 40, width - 15, (220, 120, 30))
        tick = ground_y - (ground_y - 20) / 5.0
        fill(tick - 1, tick + 1, width - 45, width - 10, (0, 0, 0))
        return image


def _as_mode(mode) -> AutoresetMode:
    try:
        return mode if isinstance(mode, AutoresetMode) else AutoresetMode(mode)
    except ValueError as error:
        raise ValueError(f"autoreset_mode must be an AutoresetMode or its value, got {mode!r}") from error


def _spaces():
    action = spaces.Box(-1.0, 1.0, (1,), np.float32)
    observation = spaces.Box(OBS_LOW.copy(), OBS_HIGH.copy(), dtype=np.float32)
    return action, observation


_HEADLESS_BACKENDS = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}


class _Viewer:
    """Matplotlib window for ``render_mode="human"``, opened on first use."""

    def __init__(self, fps):
        self.fps = fps
        self.figure = None

    def show(self, frame):
        import matplotlib.pyplot as plt

        if self.figure is None:
            plt.ion()
            self.figure, axes = plt.subplots()
            axes.set_axis_off()
            self.image = axes.imshow(frame)
        else:
            self.image.set_data(frame)
        if plt.get_backend().lower() in _HEADLESS_BACKENDS:
            self.figure.canvas.draw()  # no screen (CI, Agg): draw off-screen instead of warning every frame
        else:
            plt.pause(1.0 / self.fps)

    def close(self):
        if self.figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self.figure)
            self.figure = None


class DropTestEnv(gym.Env):
    """One semi-active drop test; see the module documentation for spaces, reward and episode end.

    Args:
        config: the drop test (:data:`gear_env.presets.F15_DROP_TEST` by default).
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        sink_rate_range, sprung_mass_scale_range, lift_ratio_range,
            friction_coefficient_range, extended_pressure_scale_range: scenario
            randomization, ``None`` or ``(low, high)``.
        bottoming_penalty, bounce_penalty: one-time reward penalties (1.0, 0.5).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(
        self,
        config: DropTestConfig = presets.F15_DROP_TEST,
        render_mode: str | None = None,
        **scenario,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.core = DropTestSimulator(1, config, **scenario)
        self.config = config
        self.action_space, self.observation_space = _spaces()
        self._render_every = max(1, round(1.0 / (self.metadata["render_fps"] * config.time_step)))
        self._viewer = None
        self.core.reset_members(self.core._all, [config])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        config = self.core.scenario(self.np_random, options)
        self.core.reset_members(self.core._all, [config])
        if self.render_mode == "human":
            self.render()
        return self.core.obs[0].copy(), self.core.info(0)

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)
        if action.size != 1:
            raise ValueError(f"action must have shape (1,), got shape {action.shape}")
        core = self.core
        core.set_command_one(action.item())
        core.step()
        terminated = bool(core.terminated[0])
        info = core.info(0)
        if terminated or core.steps[0] >= core.duration_steps:
            info["metrics"] = core.metrics(0)
        if self.render_mode == "human" and core.steps[0] % self._render_every == 0:
            self.render()
        return core.obs[0].copy(), float(core.reward[0]), terminated, False, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        frame = self.core.frame(0)
        if self.render_mode == "rgb_array":
            return frame
        if self._viewer is None:
            self._viewer = _Viewer(self.metadata["render_fps"])
        self._viewer.show(frame)
        return None

    def close(self):
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_viewer"] = None  # a matplotlib window does not pickle
        return state


class DropTestVectorEnv(gym.vector.VectorEnv):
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
            default ``config.duration / config.time_step``.
        autoreset_mode: ``NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``
            (reset with ``options={"reset_mask": mask}``).
        record_metrics: record trajectories for ``info["metrics"]`` (costs
            ``40·num_envs·(max_episode_steps + 1)`` bytes, 246 MB at 4096).
        render_mode: ``None`` or ``"rgb_array"`` (a tuple of frames).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        config: DropTestConfig = presets.F15_DROP_TEST,
        max_episode_steps: int | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        record_metrics: bool = True,
        render_mode: str | None = None,
        **scenario,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.autoreset_mode = _as_mode(autoreset_mode)
        self.metadata = dict(self.metadata, autoreset_mode=self.autoreset_mode)
        self.render_mode = render_mode
        duration_steps = int(round(config.duration / config.time_step))
        self.max_episode_steps = duration_steps if max_episode_steps is None else int(max_episode_steps)
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be positive, got {max_episode_steps!r}")
        self.core = DropTestSimulator(
            num_envs,
            config,
            record=record_metrics,
            capacity=max(self.max_episode_steps, duration_steps) + 1,
            **scenario,
        )
        self.num_envs = self.core.num_members
        self.config = config
        self.single_action_space, self.single_observation_space = _spaces()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._truncated = np.zeros(self.num_envs, dtype=np.bool_)
        self._actions = np.zeros(self.num_envs)
        self.core.reset_members(self.core._all, [config] * self.num_envs)

    def _seed(self, i, seed):
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)

    def reset(self, *, seed=None, options=None):
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, numbers.Integral):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed must be None, an int or {n} seeds, got {len(seeds)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=np.bool_)
        else:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True entry")
        index = np.flatnonzero(mask)
        for i in index:
            self._seed(i, seeds[i])
        configs = [self.core.scenario(self._rngs[i], options) for i in index]
        self.core.reset_members(mask, configs)
        self._autoreset[mask] = False
        infos = self._sensed_info(mask)
        return self.core.obs.copy(), infos

    def step(self, actions):
        core = self.core
        actions = np.asarray(actions, dtype=np.float64)
        if actions.size != self.num_envs:
            raise ValueError(f"actions must have shape ({self.num_envs}, 1), got {actions.shape}")
        self._actions[:] = actions.reshape(-1)
        mode = self.autoreset_mode
        if mode == AutoresetMode.DISABLED and self._autoreset.any():
            raise RuntimeError(
                f"sub-environments {np.flatnonzero(self._autoreset).tolist()} ended; "
                "reset them with reset(options={'reset_mask': mask}) before stepping (autoreset_mode DISABLED)"
            )
        core.set_command(self._actions)
        restarting = self._autoreset if mode == AutoresetMode.NEXT_STEP else core._none
        if restarting.any():
            stepped = ~restarting
            core.step(stepped)
            restart = restarting.copy()
            core.reset_members(restart, [core.scenario(self._rngs[i]) for i in np.flatnonzero(restart)])
            core.reward[restart] = 0.0
            core.terminated[restart] = False
        else:
            stepped = core._all
            core.step()
        terminated = core.terminated.copy()
        truncated = np.logical_and(core.steps >= self.max_episode_steps, stepped)
        rewards = core.reward.copy()
        ended = np.flatnonzero(terminated | truncated)
        infos = self._sensed_info(None)
        reported = ended if core.record else ()
        if mode == AutoresetMode.SAME_STEP and ended.size:
            # As SyncVectorEnv: the ended episode's last observation and info move to final_obs / final_info.
            for i in ended:
                final = core.info(i)
                if core.record:
                    final["metrics"] = core.metrics(i)
                infos = self._add_info(infos, {"final_obs": core.obs[i].copy(), "final_info": final}, i)
            mask = np.zeros(self.num_envs, dtype=np.bool_)
            mask[ended] = True
            core.reset_members(mask, [core.scenario(self._rngs[i]) for i in ended])
            fresh = self._sensed_info(None)
            for key in fresh:
                if not key.startswith("_"):
                    infos[key][mask] = fresh[key][mask]
        else:
            for i in reported:
                infos = self._add_info(infos, {"metrics": core.metrics(i)}, i)
        if mode != AutoresetMode.SAME_STEP:
            self._autoreset = terminated | truncated
        return core.obs.copy(), rewards, terminated, truncated, infos

    def _sensed_info(self, mask):
        sensed = self.core.sensed
        present = np.ones(self.num_envs, dtype=np.bool_) if mask is None else mask.copy()
        infos = {}
        for k, key in enumerate(INFO_KEYS):
            column = sensed[:, k].copy()
            if mask is not None:
                column[~mask] = 0.0
            infos[key] = column
            infos["_" + key] = present.copy()
        return infos

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self.core.frame(i) for i in range(self.num_envs))
