"""The paper's stand-alone actuator test (MODEL.md section 5): :func:`actuator_test` and its half-sine input.

Returns a :class:`~gear_env.simulate.trajectory.Trajectory` in SI units.
"""

import math
from dataclasses import replace

import numpy as np

from gear_env.params.actuator import ActuatorTestConfig
from gear_env.physics import actuator as ac
from gear_env.physics import integrate
from gear_env.simulate.trajectory import Trajectory, check_finite

#: End of the paper's half-sine input ``x(t) = sin(t/2)`` (s).
HALF_SINE_END = 2.0 * math.pi
#: Stroke of the simple model per unit ``c_x/c_y`` over the half sine: ``∫₀^2π sin(t/2) dt = 4`` (s).
HALF_SINE_INTEGRAL = 4.0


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
    n_steps, dt = config.num_steps, config.step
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
    check_finite(states, "actuator_test")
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
