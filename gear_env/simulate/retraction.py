"""The paper's actuator test and the nose-gear retraction (MODEL.md sections 5 and 6).

Both return a :class:`~gear_env.simulate.trajectory.Trajectory` in SI units.
"""

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from gear_env.params.actuator import ActuatorTestConfig
from gear_env.params.retraction import RetractionConfig
from gear_env.physics import actuator as ac
from gear_env.physics import integrate
from gear_env.physics import retraction as rt
from gear_env.simulate.trajectory import Trajectory

#: End of the paper's half-sine input ``x(t) = sin(t/2)`` (s).
HALF_SINE_END = 2.0 * math.pi
#: Stroke of the simple model per unit ``c_x/c_y`` over the half sine: ``∫₀^2π sin(t/2) dt = 4`` (s).
HALF_SINE_INTEGRAL = 4.0

RETRACTION_MODES = ("actuator", "constant_velocity", "force")


def half_sine(time):
    """The paper's test input: ``sin(t/2)`` for ``0 ≤ t ≤ 2π``, else 0 (-)."""
    time = np.asarray(time, dtype=float)
    return np.where((time >= 0.0) & (time <= HALF_SINE_END), np.sin(0.5 * time), 0.0)


def half_sine_step_average(start, dt):
    """Average of :func:`half_sine` over ``[start, start + dt]``, exactly: ``(2/dt)·(cos(a/2) − cos(b/2))``."""
    a = np.clip(start, 0.0, HALF_SINE_END)
    b = np.clip(np.asarray(start) + dt, 0.0, HALF_SINE_END)
    return 2.0 * (np.cos(0.5 * a) - np.cos(0.5 * b)) / dt


def actuator_test(config: ActuatorTestConfig | None = None, model: str | None = None) -> Trajectory:
    """The paper's stand-alone actuator test.

    At rest at ``initial_length`` (25 in), input ``x(t) = sin(t/2)`` for
    ``0 ≤ t ≤ 2π`` then 0, for ``config.duration`` (8π s).  The input is held
    over each step at its exact average over the step, so the simple model's
    stroke is exact; the step is ``time_step`` shortened (if needed) so that a
    whole number of steps ends at ``duration``.

    Args:
        config: the test; ``ActuatorTestConfig()`` (the paper's) by default.
        model: overrides ``config.actuator.model`` ("simple", "compressible", "turbulent").

    Returns:
        Series ``displacement`` (m, from the initial length), ``length`` (m),
        ``velocity`` (m/s), ``load_pressure`` (Pa), ``input`` (the signal ``x(t)``
        at the sample times, -) and ``held_input`` (the value held over the step
        starting there, -).  Metrics: ``expected_displacement`` ``(c_x/c_y)·4``
        (m), ``final_displacement``, ``peak_displacement`` (m),
        ``overshoot`` (peak / expected − 1), ``final_length`` (m),
        ``peak_pressure`` (max ``|P_L|``, Pa), ``max_substeps``.
    """
    config = ActuatorTestConfig() if config is None else config
    if model is not None:
        config = replace(config, actuator=replace(config.actuator, model=model))
    actuator = config.actuator
    n_steps = int(math.ceil(config.duration / config.time_step - 1e-9))
    dt = config.duration / n_steps
    time = np.arange(n_steps + 1) * dt
    held = half_sine_step_average(time, dt)
    held[-1] = 0.0
    params = ac.pack_actuator(actuator)[None, :]
    state = np.zeros((1, len(ac.ACTUATOR_STATE)))
    states = np.empty((n_steps + 1, len(ac.ACTUATOR_STATE)))
    states[0] = state[0]
    command = np.zeros((1, 1))
    most = 0
    for step in range(n_steps):
        command[0, 0] = held[step]
        most = max(most, integrate.advance(integrate.ACTUATOR, state, params, command, dt, config.max_substep))
        states[step + 1] = state[0]
    _check_finite(states, "actuator_test")
    displacement = states[:, ac.Y]
    if actuator.model == "simple":
        velocity = actuator.velocity_gain * held
    else:
        velocity = states[:, ac.YDOT]
    expected = actuator.velocity_gain * HALF_SINE_INTEGRAL
    peak = float(displacement.max())
    series = {
        "displacement": displacement,
        "length": actuator.initial_length + displacement,
        "velocity": velocity,
        "load_pressure": states[:, ac.PRESSURE],
        "input": half_sine(time),
        "held_input": held,
    }
    metrics = {
        "expected_displacement": expected,
        "final_displacement": float(displacement[-1]),
        "peak_displacement": peak,
        "overshoot": peak / expected - 1.0,
        "final_length": float(actuator.initial_length + displacement[-1]),
        "peak_pressure": float(np.abs(states[:, ac.PRESSURE]).max()),
        "max_substeps": float(most),
    }
    return Trajectory(time=time, series=series, metrics=metrics)


def retraction(
    config: RetractionConfig | None = None,
    mode: str = "actuator",
    command: Callable[[float], float] | None = None,
) -> Trajectory:
    """A retraction of the nose gear from the down-lock.

    Modes:

    * ``"constant_velocity"``: the paper's Working Model experiment, the
      actuator shortening at constant speed to the up-lock in
      ``config.nominal_time`` (inverse dynamics, no integration); its force
      against stroke is the reference path ``F_ref(y)``.
    * ``"actuator"``: the servo-hydraulic actuator drives the leg with the
      servo signal ``command(t)`` (-, clamped to ``[−1, 1]``); the default is full
      input, ``x = 1``, for the whole run, which retracts to the up-lock and then
      holds the leg against it at up to the relief pressure.
    * ``"force"``: a prescribed piston force ``command(t)`` (N); the default is the
      constant-velocity retraction's force against time, so that the leg should
      reach the up-lock at ``nominal_time``.

    Integrated modes start at rest on the down-lock, run ``config.duration``
    and hold ``command`` over each ``time_step`` at its value mid-step.

    Returns:
        Series ``angle`` (rad), ``angle_rate`` (rad/s), ``stroke`` ``ℓ(0) − ℓ(θ)``
        (m), ``stroke_rate`` (m/s), ``actuator_length`` (m), ``actuator_force``
        (N, the piston force along the actuator, positive pulling); the
        integrated modes add ``load_pressure`` (Pa), ``command`` (the held
        input), ``absorbed_energy`` and ``energy_residual`` (J, the energy
        balance, zero for exact integration); the constant-velocity mode adds
        ``gravity_torque``, ``drag_torque`` and ``hinge_torque`` (N·m).
        Metrics: ``retraction_time`` (s, first time ``θ`` reaches ``θ_up``, NaN
        if never), ``reached_uplock`` (bool), ``peak_actuator_force`` (N, largest
        ``|F|`` before the up-lock, or over the run if it is not reached),
        ``final_angle`` (rad), ``retraction_work`` (J, ``∫F dy`` up to the
        up-lock); the integrated modes add ``peak_pressure`` (Pa),
        ``max_energy_residual`` (J) and ``max_substeps``.
    """
    config = RetractionConfig() if config is None else config
    if mode not in RETRACTION_MODES:
        raise ValueError(f"mode must be one of {list(RETRACTION_MODES)}, got {mode!r}")
    if mode == "constant_velocity":
        return _constant_velocity(config)
    params = rt.pack_retraction(config, force_input=(mode == "force"))
    if command is None:
        if mode == "actuator":

            def command(t):
                return 1.0

        else:
            grid = np.linspace(0.0, config.nominal_time, 4001)
            cruise = rt.constant_velocity_retraction(config, grid)["actuator_force"]

            def command(t):
                return float(np.interp(t, grid, cruise))

    n_steps = int(round(config.duration / config.time_step))
    dt = config.time_step
    time = np.arange(n_steps + 1) * dt
    state = rt.retraction_initial_state(config, params)[None, :].copy()
    states = np.empty((n_steps + 1, len(rt.RETRACTION_STATE)))
    states[0] = state[0]
    held = np.empty(n_steps + 1)
    held_command = np.zeros((1, 1))
    most = 0
    for step in range(n_steps):
        held[step] = float(command(time[step] + 0.5 * dt))
        held_command[0, 0] = held[step]
        most = max(
            most, integrate.advance(integrate.RETRACTION, state, params[None, :], held_command, dt, config.max_substep)
        )
        states[step + 1] = state[0]
    held[-1] = held[-2] if n_steps else 0.0
    _check_finite(states, "retraction")
    force, stroke, stroke_rate = rt.actuator_force(states, params, held[:, None])
    length = params[rt.REST_LENGTH] - stroke
    residual = rt.retraction_energy_residual(states, params)
    series = {
        "angle": states[:, rt.THETA],
        "angle_rate": states[:, rt.OMEGA],
        "stroke": stroke,
        "stroke_rate": stroke_rate,
        "actuator_length": length,
        "actuator_force": force,
        "load_pressure": states[:, rt.PRESSURE],
        "command": held,
        "absorbed_energy": states[:, rt.ABSORBED],
        "energy_residual": residual,
    }
    metrics = _retraction_metrics(time, series, config)
    metrics["peak_pressure"] = float(np.abs(states[:, rt.PRESSURE]).max())
    metrics["max_energy_residual"] = float(np.abs(residual).max())
    metrics["max_substeps"] = float(most)
    return Trajectory(time=time, series=series, metrics=metrics)


def _constant_velocity(config: RetractionConfig) -> Trajectory:
    n_steps = max(1, int(round(config.nominal_time / config.time_step)))
    time = np.linspace(0.0, config.nominal_time, n_steps + 1)
    path = rt.constant_velocity_retraction(config, time)
    params = rt.pack_retraction(config)
    length, _, _ = rt.linkage(path["angle"], params)
    series = {name: values for name, values in path.items() if name not in ("time", "angle_acceleration")}
    series["actuator_length"] = length
    return Trajectory(time=time, series=series, metrics=_retraction_metrics(time, series, config))


def _retraction_metrics(time, series, config: RetractionConfig) -> dict:
    angle = series["angle"]
    up = config.geometry.up_lock_angle
    # The constant-velocity path ends on θ_up up to rounding; the tolerance is far below a sample's motion.
    crossed = np.nonzero(angle >= up - 1e-9)[0]
    if crossed.size:
        i = int(crossed[0])
        if i == 0:
            retraction_time = float(time[0])
        else:
            fraction = np.clip((up - angle[i - 1]) / (angle[i] - angle[i - 1]), 0.0, 1.0)
            retraction_time = float(time[i - 1] + fraction * (time[i] - time[i - 1]))
        end = i + 1
    else:
        retraction_time = math.nan
        end = len(time)
    force = series["actuator_force"][:end]
    stroke = series["stroke"][:end]
    work = float(np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(stroke))) if end > 1 else 0.0
    return {
        "retraction_time": retraction_time,
        "reached_uplock": bool(crossed.size),
        "peak_actuator_force": float(np.abs(force).max()),
        "final_angle": float(angle[-1]),
        "retraction_work": work,
    }


def _check_finite(states: np.ndarray, where: str) -> None:
    if not np.all(np.isfinite(states)):
        raise FloatingPointError(f"{where}: the integration produced non-finite states")
