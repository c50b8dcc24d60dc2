"""The paper's stand-alone servo-hydraulic actuator as Gymnasium environments.

:class:`ActuatorEnv` (its docstring is the environment's documentation: physics, spaces, reward, episode
end, arguments), :class:`ActuatorVectorEnv` and their batched core :class:`ActuatorSimulator`.
"""

import math
from dataclasses import dataclass, replace

import numba
import numpy as np

from gear_env import presets
from gear_env._jit import inline_kernel, kernel
from gear_env.envs.base import GearEnv, GearVectorEnv
from gear_env.envs.checks import check_number, check_weight
from gear_env.envs.core import Simulator, compile_step, write_observation
from gear_env.envs.rendering import Canvas, load_colour
from gear_env.params.actuator import ACTUATOR_MODELS, ActuatorTestConfig
from gear_env.physics import actuator as ac
from gear_env.physics import integrate
from gear_env.simulate.actuator import HALF_SINE_INTEGRAL, actuator_test

#: Preview of the reference, in steps ahead.
PREVIEW_STEPS = (10, 20, 40)
REFERENCES = ("paper", "step")

KNOBS = ("amplitude",)
KNOB_RANGES = {"amplitude": "amplitude_range"}

OBSERVATION = (
    "error",
    "displacement",
    "velocity",
    "load_pressure",
    "reference",
    *(f"reference_ahead_{k}" for k in PREVIEW_STEPS),
    "servo_input",
    "time",
)
OBS_LOW = np.array([-3.0, -3.0, -5.0, -1.5, -3.0, -3.0, -3.0, -3.0, -1.0, 0.0], dtype=np.float32)
OBS_HIGH = np.array([3.0, 3.0, 5.0, 1.5, 3.0, 3.0, 3.0, 3.0, 1.0, 2.0], dtype=np.float32)
_LOW = OBS_LOW.astype(np.float64)
_HIGH = OBS_HIGH.astype(np.float64)

INFO_KEYS = ("time", "displacement", "velocity", "load_pressure", "reference", "servo_input")
RECORD = ("displacement", "reference", "load_pressure")

# Per-member floats.
_AMPLITUDE, _PREVIOUS = range(2)
# Environment-wide constants passed to the kernel.
_Y_SCALE, _V_SCALE, _P_SCALE, _T_SCALE, _WEIGHT, _RATE_PENALTY, _DT = range(7)


@dataclass(frozen=True)
class ActuatorEpisode:
    """What a reset draws: the test and the reference's amplitude (m)."""

    config: ActuatorTestConfig
    amplitude: float

    def __post_init__(self):
        if not (math.isfinite(self.amplitude) and self.amplitude > 0.0):
            raise ValueError(f"amplitude must be a finite positive length (m), got {self.amplitude!r}")


def _step_members(
    state, params, command, dt, max_substep, scales, profile, preview, member, steps, record, values, obs, sensed,
    reward, active, fresh, bad,
):  # fmt: skip
    """Advance the active members one step ``dt`` (:func:`gear_env.physics.integrate.advance_members`), then sense
    and reward them (with ``fresh``, a reset, only the latter); count failures."""
    n = state.shape[0]
    chunks = min(n, integrate.PARALLEL_CHUNKS)
    failures = 0
    # Each chunk's members are advanced, then updated, in one parallel region (see the drop test's).
    for chunk in numba.prange(chunks):
        start, stop = chunk * n // chunks, (chunk + 1) * n // chunks
        if not fresh:
            integrate.advance_members(
                ac.actuator_derivatives, ac.actuator_stiffness_rate, state, params, command, dt, max_substep, active,
                start, stop,
            )  # fmt: skip
        for i in range(start, stop):
            if not active[i]:
                bad[i] = False
                continue
            failures += _update_one(
                i, state, params, command, scales, profile, preview, member, steps, record, values, obs, sensed,
                reward, fresh, bad,
            )  # fmt: skip
    return failures


@kernel
def _reference(profile, amplitude, k):
    """``y_ref`` at step ``k``: the profile holds its last value beyond its end."""
    return amplitude * profile[min(k, profile.shape[0] - 1)]


@inline_kernel
def _update_one(
    i, state, params, command, scales, profile, preview, member, steps, record, values, obs, sensed, reward, fresh,
    bad,
):  # fmt: skip
    bad[i] = False
    for j in range(state.shape[1]):
        if not np.isfinite(state[i, j]):
            bad[i] = True
            return 1
    y, p = state[i], params[i]
    x = ac.clamp_input(command[i, 0])
    simple = p[ac.MODEL_SIMPLE]
    # The simple model's velocity is algebraic; its state column stays at rest.
    velocity = simple * ac.simple_velocity(x, p) + (1.0 - simple) * y[ac.YDOT]
    if fresh:
        steps[i] = 0
        member[i, _PREVIOUS] = x
        r = 0.0
    else:
        steps[i] += 1
    amplitude = member[i, _AMPLITUDE]
    k = steps[i]
    reference = _reference(profile, amplitude, k)
    error = reference - y[ac.Y]
    if not fresh:
        change = 0.5 * (x - member[i, _PREVIOUS])
        e = error / scales[_Y_SCALE]
        r = -scales[_WEIGHT] * (e * e + scales[_RATE_PENALTY] * change * change)
        member[i, _PREVIOUS] = x
    reward[i] = r
    if record.shape[0] > 0:
        record[k, i, 0] = y[ac.Y]
        record[k, i, 1] = reference
        record[k, i, 2] = y[ac.PRESSURE]
    time = k * scales[_DT]
    sensed[i, 0] = time
    sensed[i, 1] = y[ac.Y]
    sensed[i, 2] = velocity
    sensed[i, 3] = y[ac.PRESSURE]
    sensed[i, 4] = reference
    sensed[i, 5] = x
    a0 = scales[_Y_SCALE]
    v = values[i]
    v[0] = error / a0
    v[1] = y[ac.Y] / a0
    v[2] = velocity / scales[_V_SCALE]
    v[3] = y[ac.PRESSURE] / scales[_P_SCALE]
    v[4] = reference / a0
    for n in range(preview.shape[0]):
        v[5 + n] = _reference(profile, amplitude, k + preview[n]) / a0
    v[5 + preview.shape[0]] = x
    v[6 + preview.shape[0]] = time / scales[_T_SCALE]
    if not write_observation(v, obs, i, _LOW, _HIGH):
        bad[i] = True
        return 1
    return 0


_step_serial, _step_threaded = compile_step(_step_members)


def reference_profile(config: ActuatorTestConfig, reference: str) -> np.ndarray:
    """``y_ref / amplitude`` at the test's sample times (``duration_steps + 1`` values).

    ``"paper"``: the simple model's response to the paper's half sine
    (:func:`gear_env.simulate.actuator_test` with ``model="simple"``) over its
    final stroke ``4·c_x/c_y``; ``"step"``: 0 at ``t = 0``, 1 after.
    """
    if reference == "paper":
        test = actuator_test(config, model="simple")
        return test.series["displacement"] / test.metrics["expected_displacement"]
    profile = np.ones(ActuatorSimulator.duration_steps_for(config) + 1)
    profile[0] = 0.0
    return profile


def observation_scales(config: ActuatorTestConfig, amplitude: float | None = None) -> dict:
    """The fixed calibration of the observation (see :class:`ActuatorEnv`'s table), in SI.

    ``amplitude`` (``A₀``, m: the given amplitude, by default the nominal
    ``velocity_gain · HALF_SINE_INTEGRAL``; the environment passes the top of
    its amplitude range), ``velocity`` (``v₀``, the velocity gain, m/s),
    ``pressure`` (``P_s``, Pa) and ``time`` (``T``, the test's duration, s).
    """
    a = config.actuator
    return {
        "amplitude": a.velocity_gain * HALF_SINE_INTEGRAL if amplitude is None else amplitude,
        "velocity": a.velocity_gain,
        "pressure": a.supply_pressure,
        "time": config.duration,
    }


class ActuatorSimulator(Simulator):
    """``N`` stand-alone actuators advanced together: the one place wiring physics, reward and observation.

    Arrays (one row per member): ``state`` ``(N, 3)`` in
    :data:`gear_env.physics.actuator.ACTUATOR_STATE` layout, ``params`` packed
    by :func:`gear_env.physics.actuator.pack_actuator`, ``command`` ``(N, 1)``
    the servo signal held over the last step, ``obs`` ``(N, 10)`` float32,
    ``sensed`` ``(N, 6)`` the SI values of :data:`INFO_KEYS`; the reference is
    ``amplitude·profile[k]`` with one shared :func:`reference_profile`.

    Args:
        num_members: ``N``.
        config: the test (:data:`gear_env.presets.PAPER_ACTUATOR_TEST`).
        record: keep each member's trajectory for :meth:`metrics` (``24·N·capacity`` bytes).
        capacity: recorded steps allotted per member before growing.
        actuator_model, reference, amplitude, amplitude_range, action_rate_penalty: see :class:`ActuatorEnv`.
    """

    NAME, DEFAULT_CONFIG, STATE = "actuator test", presets.PAPER_ACTUATOR_TEST, ac.ACTUATOR_STATE
    CONFIG_TYPE = ActuatorTestConfig
    KNOBS, KNOB_RANGES, INFO_KEYS, RECORD, OBS_LOW, OBS_HIGH = KNOBS, KNOB_RANGES, INFO_KEYS, RECORD, OBS_LOW, OBS_HIGH

    def __init__(
        self,
        num_members: int,
        config: ActuatorTestConfig = presets.PAPER_ACTUATOR_TEST,
        *,
        actuator_model: str | None = None,
        reference: str = "paper",
        amplitude: float | None = None,
        amplitude_range=None,
        action_rate_penalty: float = 0.01,
        record: bool = True,
        capacity: int | None = None,
    ):
        self.check_config(config)
        if actuator_model is not None:
            if actuator_model not in ACTUATOR_MODELS:
                known = list(ACTUATOR_MODELS)
                raise ValueError(f"actuator_model must be None or one of {known}, got {actuator_model!r}")
            config = replace(config, actuator=replace(config.actuator, model=actuator_model))
        if reference not in REFERENCES:
            raise ValueError(f"reference must be one of {list(REFERENCES)}, got {reference!r}")
        penalty = check_weight("action_rate_penalty", action_rate_penalty)
        if amplitude is None:
            amplitude = config.actuator.velocity_gain * HALF_SINE_INTEGRAL
        nominal = ActuatorEpisode(config, check_number("amplitude", amplitude))
        dt = config.step  # as actuator_test: a whole number of steps ends at the duration
        ranges = {"amplitude": amplitude_range}
        self._setup(num_members, config, nominal, ranges, record, capacity, dt, config.max_substep)
        top = self.ranges["amplitude"][1] if self.ranges["amplitude"] else nominal.amplitude
        self.reference = reference
        self.profile = reference_profile(config, reference)
        self.preview = np.array(PREVIEW_STEPS, dtype=np.int64)
        obs_scales = observation_scales(config, top)
        self.scales = np.array(
            [
                obs_scales["amplitude"],
                obs_scales["velocity"],
                obs_scales["pressure"],
                obs_scales["time"],
                dt / config.duration,
                penalty,
                dt,
            ]
        )
        self.member = np.zeros((self.num_members, 2))
        self._values = np.zeros((self.num_members, len(OBS_LOW)))

    @classmethod
    def duration_steps_for(cls, config) -> int:
        # As actuator_test: the step is shortened so that a whole number of steps ends at the duration.
        return config.num_steps

    def pack(self, episode: ActuatorEpisode) -> np.ndarray:
        return ac.pack_actuator(episode.config.actuator)

    def with_knob(self, episode: ActuatorEpisode, name: str, value: float) -> ActuatorEpisode:
        if name == "amplitude":
            return replace(episode, amplitude=value)
        raise ValueError(f"unknown scenario option {name!r}; known: {', '.join(KNOBS)}")

    def _start(self, i: int, episode: ActuatorEpisode) -> None:
        self.state[i] = 0.0
        self.command[i, 0] = 0.0
        self.member[i, _AMPLITUDE] = episode.amplitude

    def _kernel_call(self, mask, fresh):
        step = _step_threaded if self._threaded else _step_serial
        return step, (
            self.state,
            self.params,
            self.command,
            self.dt,
            self.max_substep,
            self.scales,
            self.profile,
            self.preview,
            self.member,
            self.steps,
            self.trajectory,
            self._values,
            self.obs,
            self.sensed,
            self.reward,
            mask,
            fresh,
            self._bad,
        )

    def _episode_metrics(self, i, time, series):
        """RMS and final tracking error, peak and final displacement (m), peak ``|P_L|`` (Pa)."""
        displacement, reference, pressure = (series[:, k] for k in range(len(RECORD)))
        error = reference - displacement
        return {
            "rms_error": float(np.sqrt(np.mean(error**2))),
            "final_error": float(error[-1]),
            "peak_displacement": float(displacement.max()),
            "final_displacement": float(displacement[-1]),
            "peak_pressure": float(np.abs(pressure).max()),
        }

    # Rendering ------------------------------------------------------------------------------------

    def frame(self, i: int, height: int = 200, width: int = 480) -> np.ndarray:
        """An ``(height, width, 3)`` uint8 picture of member ``i``: cylinder, piston, rod, load, reference.

        The cylinder (grey) with its bore coloured by the load pressure (blue
        negative, red positive, saturating near ``±0.1 %`` of ``P_s``); the
        piston (black) and rod carry the load mass (blue block), 100 px per
        ``A₀`` of displacement; the red marker is where the load's face would
        stand at the reference.
        """
        canvas = Canvas(height, width)
        a0 = self.scales[_Y_SCALE]
        pixels = 100.0 / a0
        y, reference = self.sensed[i, 1], self.sensed[i, 4]
        pressure = self.sensed[i, 3] / (1e-3 * self.scales[_P_SCALE])
        mid = height // 2
        piston = float(np.clip(100.0 + y * pixels, 30.0, 250.0))
        canvas.fill(mid - 32, mid + 32, 20, 262, (120, 120, 120))
        canvas.fill(mid - 26, mid + 26, 24, 258, (235, 235, 235))
        canvas.fill(mid - 26, mid + 26, 24, piston, load_colour(0.5 + 0.5 * math.tanh(pressure)))
        canvas.fill(mid - 26, mid + 26, piston, piston + 8, (0, 0, 0))
        face = piston + 150.0
        canvas.fill(mid - 4, mid + 4, piston + 8, face, (60, 60, 60))
        canvas.fill(mid - 30, mid + 30, face, face + 40, (90, 120, 200))
        canvas.line(face + 40, mid, width - 6, mid, (0, 120, 0), 2)
        canvas.fill(mid - 40, mid + 40, width - 6, width, (60, 60, 60))
        marker = 250.0 + reference * pixels
        canvas.fill(mid - 55, mid - 35, marker - 2, marker + 2, (220, 30, 30))
        canvas.fill(mid + 35, mid + 55, marker - 2, marker + 2, (220, 30, 30))
        return canvas.image


class ActuatorEnv(GearEnv):
    """One stand-alone actuator tracking a displacement reference, ``gear_env/Actuator-v0``.

    ## Description

    The actuator of MODEL.md section 5 on its test load (a 2,000 kg mass, a soft
    spring and a damper; :class:`gear_env.params.ActuatorParams`): a servo valve
    feeds a cylinder whose piston moves the load.  The agent is the servo valve:
    every ``time_step`` (about 27 ms, the paper's step) it sets the spool signal
    ``x``.  The goal is to make the displacement ``y`` follow a reference
    ``y_ref(t)``.  By default the reference is the paper's test: the
    response of the *simple* model (``ẏ = (c_x/c_y)·x``) to the half sine
    ``x(t) = sin(t/2)`` on ``0 ≤ t ≤ 2π``, a smooth 4 in stroke held from 2π s on;
    the chosen compressible load (hydraulic mode 0.84 rad/s, leak-back time 40 s)
    overshoots it by 11 % and drifts back when driven open-loop by the same input,
    so tracking needs feedback.  ``reference="step"`` asks for a step of the same
    amplitude at ``t = 0⁺``.

    ``actuator_model`` picks the equations: ``"simple"``, ``"compressible"`` (the
    paper's "more complex" model) or ``"turbulent"`` (orifice valve law).  Physics
    and integration are the package's own
    (:func:`gear_env.physics.actuator.actuator_derivatives`,
    :func:`gear_env.physics.integrate.advance_members`): the environment with the half-sine
    input held at its step averages reproduces :func:`gear_env.simulate.actuator_test`.

    :class:`ActuatorSimulator` is the batched core; :class:`ActuatorEnv` is one
    actuator, :class:`ActuatorVectorEnv` runs ``num_envs`` in one integrator call.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``:

    | Num | Action | Min | Max |
    |-----|--------|-----|-----|
    | 0 | servo (spool) signal ``x``, held over the step | -1 | 1 (extending at ``c_x/c_y`` = 1 in/s unloaded) |

    Actions outside ``[-1, 1]`` are clipped.  A NaN or infinite action raises
    ``ValueError`` and leaves the environment exactly as it was.

    ## Observation Space

    ``Box(low, high, (10,), float32)``, scaled and clipped to the bounds.  Fixed per
    environment: ``A₀`` the largest reference amplitude (the top of
    ``amplitude_range``, else the amplitude, by default ``4·c_x/c_y`` = 0.1016 m),
    ``v₀ = c_x/c_y``, ``P_s`` the supply pressure, ``T`` the test's duration.

    | Num | Observation | Unit before scaling | Min | Max |
    |-----|-------------|---------------------|-----|-----|
    | 0 | tracking error ``(y_ref − y)`` / ``A₀`` | m | -3 | 3 |
    | 1 | displacement ``y`` / ``A₀`` (from the 25 in start) | m | -3 | 3 |
    | 2 | velocity / ``v₀`` (the simple model's is ``(c_x/c_y)·x``) | m/s | -5 | 5 |
    | 3 | load pressure / ``P_s`` (within about ±0.002 under the paper's load) | Pa | -1.5 | 1.5 |
    | 4 | reference ``y_ref(t)`` / ``A₀`` | m | -3 | 3 |
    | 5–7 | preview ``y_ref(t + k·Δt)`` / ``A₀``, ``k`` = 10, 20, 40 steps (:data:`PREVIEW_STEPS`) | m | -3 | 3 |
    | 8 | servo signal held over the last step (makes the action-rate penalty Markov) | - | -1 | 1 |
    | 9 | time / ``T`` | s | 0 | 2 |

    ## Rewards

    Each step, with ``Δt`` the step and ``x_{k−1}`` the previous signal (0 at reset):
    ``−(Δt/T)·[((y_ref − y)/A₀)² + action_rate_penalty·((x_k − x_{k−1})/2)²]``.

    * The tracking term is the task: the return is minus the mean squared error
      over the test, in units of the amplitude.
    * The small action-rate term (``action_rate_penalty`` 0.01) is there because a
      bang-bang or chattering spool, which the tracking term alone would not
      discourage, wears the valve, excites the lightly damped hydraulic mode and
      asks for bandwidth a real servo valve does not have; a smooth signal pays
      almost nothing for it.

    ## Starting State

    At rest at ``initial_length`` (25 in, ``y = 0``) with no load pressure, the
    servo at 0.  With ``amplitude_range`` the reference amplitude is drawn
    uniformly from it with ``np_random`` at every reset.

    ## Episode End

    * Termination: none (a tracking task has no goal state); a non-finite state
      raises ``FloatingPointError`` naming the state, and no NaN observation is
      ever returned.
    * Truncation: by the registered ``max_episode_steps`` (931 steps: the paper's
      8π s at the 0.027 s step shortened so that a whole number of steps ends at
      8π s, as :func:`gear_env.simulate.actuator_test` does) through ``TimeLimit``
      (for the default test: a ``config`` of another duration wants
      ``gym.make(..., max_episode_steps=n)`` with its own ``n``);
      :class:`ActuatorVectorEnv` truncates itself.  The reference holds its last
      value beyond the test's duration.

    ## Information

    Every ``reset`` and ``step``, SI: ``time`` (s), ``displacement`` (m),
    ``velocity`` (m/s), ``load_pressure`` (Pa), ``reference`` (m), ``servo_input``
    (-).  On every step at or after the test's duration, also ``metrics``:
    ``rms_error`` (m, RMS of ``y_ref − y`` over the samples), ``final_error`` (m),
    ``peak_displacement`` (m), ``final_displacement`` (m) and ``peak_pressure``
    (Pa, largest ``|P_L|``, as :func:`gear_env.simulate.actuator_test`).

    ## Arguments

    ```python
    import gymnasium as gym
    import gear_env

    env = gym.make("gear_env/Actuator-v0", actuator_model="turbulent", reference="step", amplitude_range=(0.05, 0.15))
    obs, info = env.reset(seed=0, options={"amplitude": 0.1})
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = gym.make_vec("gear_env/Actuator-v0", num_envs=1024)  # ActuatorVectorEnv, self-truncating
    ```

    * ``config``: a :class:`gear_env.params.ActuatorTestConfig`, default
      :data:`gear_env.presets.PAPER_ACTUATOR_TEST`.
    * ``actuator_model``: ``"simple"``, ``"compressible"`` or ``"turbulent"``;
      ``None`` (default) keeps ``config.actuator.model``, ``"compressible"`` for
      the preset.
    * ``reference``: ``"paper"`` (default) or ``"step"``.
    * ``amplitude``: the reference's amplitude (m), default ``4·c_x/c_y``
      (0.1016 m, the paper's stroke); ``amplitude_range``: ``None`` or a positive
      ``(low, high)`` (m) drawn at every reset.
    * ``action_rate_penalty``: the weight above.
    * ``render_mode``: ``None``, ``"rgb_array"`` or ``"human"``.
    * ``reset(options=...)`` pins ``amplitude`` (m) for one episode; an unknown key
      or a value that is not finite and positive raises ``ValueError`` naming it.

    ## Version History

    * v0: initial version.

    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 37}
    Simulator = ActuatorSimulator


class ActuatorVectorEnv(GearVectorEnv):
    """``num_envs`` stand-alone actuators stepped by one batched integrator call.

    Same spaces, reward and info as :class:`ActuatorEnv`; sub-environment ``i``
    reset with ``seed=s`` equals ``ActuatorEnv.reset(seed=s + i)`` (see
    :class:`gear_env.envs.base.GearVectorEnv`).

    Args:
        num_envs: number of sub-environments.
        config, actuator_model, reference, amplitude, amplitude_range, action_rate_penalty: as :class:`ActuatorEnv`.
        max_episode_steps: self-truncation (default the config's test length, 931 steps for the paper's;
            ``gym.make_vec`` passes the registered 931 unless given another).
        autoreset_mode: ``NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``.
        record_metrics: record trajectories for ``info["metrics"]`` (``24·num_envs·(max_episode_steps + 1)`` bytes).
        render_mode: ``None`` or ``"rgb_array"``.
    """

    metadata = dict(GearVectorEnv.metadata, render_fps=37)
    Simulator = ActuatorSimulator
