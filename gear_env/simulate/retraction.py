"""The nose-gear retraction (MODEL.md section 6): :func:`retraction`.

Returns a :class:`~gear_env.simulate.trajectory.Trajectory` in SI units.  The
actuator test is :mod:`gear_env.simulate.actuator`; its old path here
(``gear_env.simulate.retraction.actuator_test``, ...) is a deprecated alias.
"""

from collections.abc import Callable

import numpy as np

from gear_env._deprecated import moved
from gear_env.metrics import retraction_metrics
from gear_env.params.retraction import RetractionConfig
from gear_env.physics import integrate
from gear_env.physics import retraction as rt
from gear_env.simulate.trajectory import Trajectory, check_finite

__getattr__ = moved(
    __name__,
    "gear_env.simulate.actuator",
    ("HALF_SINE_END", "HALF_SINE_INTEGRAL", "half_sine", "half_sine_step_average", "actuator_test"),
)

RETRACTION_MODES = ("actuator", "constant_velocity", "force")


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

        With the up-lock latch fitted (``config.geometry.latch``, MODEL.md section 9) the integrated modes
        also give the series ``latched`` (bool), ``lock_time`` (s since the hook closed, 0 before),
        ``lock_torque`` and ``peak_lock_torque`` (N·m, the hook's torque and its running peak, held within
        the integration's sub-steps), and the metrics ``peak_lock_torque`` (N·m), ``lock_torque_limit``
        (N·m, :func:`gear_env.physics.retraction.lock_torque_limit`) and ``lock_overload`` (``True`` when the peak
        is above it).
    """
    config = RetractionConfig() if config is None else config
    if not isinstance(config, RetractionConfig):
        raise ValueError(f"config must be a RetractionConfig, got {config!r}")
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
    check_finite(states, "retraction")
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
    if config.geometry.latch:
        series["latched"] = rt.latched(states, params)
        series["lock_time"] = states[:, rt.LOCK_TIME]
        series["lock_torque"] = rt.lock_torque(states, params)
        series["peak_lock_torque"] = states[:, rt.PEAK_LOCK]
    metrics = retraction_metrics(time, series, config)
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
    return Trajectory(time=time, series=series, metrics=retraction_metrics(time, series, config))
