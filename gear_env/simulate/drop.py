"""The paper's drop test (MODEL.md section 3, in service section 8): :func:`drop_test` and the batched
:func:`drop_tests`; :func:`calibrate_thermal_time_constant` (MODEL.md 8.2)."""

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np

from gear_env import metrics, presets
from gear_env.params import _checks
from gear_env.params.drop import DropTestConfig
from gear_env.physics import drop as dp
from gear_env.physics import integrate
from gear_env.physics import strut as st
from gear_env.simulate.trajectory import Trajectory, check_finite

#: An orifice schedule: ``area = schedule(time, state)``; ``state`` maps the names of
#: :data:`SCHEDULE_STATE` to arrays of shape ``(N,)`` (SI), one entry per drop.
OrificeSchedule = Callable[[float, Mapping[str, np.ndarray]], float | np.ndarray]

SCHEDULE_STATE = ("stroke", "stroke_rate", "tire_deflection", "tire_deflection_rate", "orifice_area", "ground_force")


def drop_test(
    config: DropTestConfig, orifice: float | OrificeSchedule | None = None, t_end: float | None = None
) -> Trajectory:
    """Condition 3: the two-mass drop test (MODEL.md section 3).

    Args:
        config: the strut, tire, drop condition and time steps.
        orifice: ``None`` for the passive strut (``strut.orifice_area``, no valve);
            a positive number for another fixed orifice (m², another passive strut:
            not clipped to the valve's range); or a schedule
            ``area = orifice(t, state)`` of time and state (see
            :data:`SCHEDULE_STATE`; arrays of shape ``(1,)`` here), evaluated once
            per ``time_step`` and held, clipped to
            ``[orifice_area_min, orifice_area_max]``, reaching the orifice
            through the valve lag ``valve_time_constant``; a value that is not
            finite, or not one area or one per drop, raises ``ValueError``.
        t_end: simulated time (s), at least one ``time_step`` and rounded to a whole
            number of them; ``config.duration`` by default.

    Returns:
        A :class:`Trajectory` sampled every ``config.time_step`` with series
        ``stroke``, ``tire_deflection``, ``sprung_position``, ``unsprung_position``
        (m, positive down / into the ground), ``stroke_rate``,
        ``tire_deflection_rate``, ``sprung_velocity``, ``unsprung_velocity`` (m/s),
        ``gas_force``, ``orifice_force``, ``friction_force``, ``stop_force``,
        ``strut_force``, ``ground_force`` (N), ``gas_pressure`` (Pa),
        ``orifice_area``, ``orifice_command`` (m²), ``absorbed_energy`` and
        ``energy_residual`` (J, the energy balance error, zero for exact
        integration); and :func:`gear_env.metrics.drop_metrics` as ``metrics``.

        Every in-service effect of the config (MODEL.md section 8) is simulated.
        When one is on (``config.in_service``) the trajectory also carries
        ``gas_temperature`` (K), ``wheel_speed`` (rad/s), ``ground_speed``
        (``u = V_x − ẋ``, m/s), ``drag_force`` (``F_x``, N, aft on the wheel),
        ``fore_aft_deflection`` (m, aft positive), ``fore_aft_rate`` (m/s),
        ``drag_work`` (J), ``upper_bearing_load``, ``lower_bearing_load``
        (``N_u``, ``N_l``) and ``bearing_friction_force`` (N, included in
        ``friction_force``), and the metrics add the in-service figures
        (:func:`gear_env.metrics.in_service_metrics`); a v0 config gives exactly
        the series and metrics it gave before section 8.
    """
    return drop_tests([config], orifice, t_end)[0]


def drop_tests(
    configs: Sequence[DropTestConfig], orifice: float | OrificeSchedule | None = None, t_end: float | None = None
) -> list[Trajectory]:
    """Many drop tests integrated as one batch; see :func:`drop_test`.

    All configs must share ``time_step``, ``max_substep`` and (unless ``t_end``
    is given) ``duration``.  A schedule receives arrays of shape ``(N,)`` and
    returns one area or an array of ``N``.
    """
    if not configs:
        raise ValueError("configs must not be empty")
    for i, config in enumerate(configs):
        if not isinstance(config, DropTestConfig):
            raise ValueError(f"configs[{i}] must be a DropTestConfig, got {config!r}")
    first = configs[0]
    for config in configs:
        for name in ("time_step", "max_substep") + (("duration",) if t_end is None else ()):
            if getattr(config, name) != getattr(first, name):
                raise ValueError(
                    f"all configs must share {name}: {getattr(config, name)!r} != {getattr(first, name)!r}"
                )
    t_end, orifice = _scalar(t_end), _scalar(orifice)
    if t_end is not None:
        _checks.positive("t_end", t_end)
        if t_end < first.time_step:
            raise ValueError(f"t_end must be at least one time_step ({first.time_step!r} s), got {t_end!r}")
    duration = first.duration if t_end is None else t_end
    dt, n_steps = first.time_step, int(round(duration / first.time_step))
    params = np.stack([dp.pack_drop(config) for config in configs])
    lowest, highest = params[:, st.ORIFICE_AREA_MIN], params[:, st.ORIFICE_AREA_MAX]
    if orifice is None:
        fixed = params[:, st.ORIFICE_AREA]
    elif callable(orifice):
        fixed = None
    else:
        _checks.positive("orifice", orifice)
        fixed = np.full(len(configs), float(orifice))
    if fixed is not None:
        # A fixed orifice has no valve: the area state starts at, and stays at, the area.
        state = np.stack([dp.drop_initial_state(c, a) for c, a in zip(configs, fixed, strict=True)])
        command = fixed[:, None].copy()
        states = integrate.trajectory(integrate.DROP_TEST, state, params, command, dt, first.max_substep, n_steps)
        commands = np.broadcast_to(command[None], (n_steps + 1,) + command.shape)
    else:
        states = np.empty((n_steps + 1, len(configs), len(dp.DROP_STATE)))
        commands = np.empty((n_steps + 1, len(configs), 1))
        state = np.stack([dp.drop_initial_state(c, c.strut.orifice_area) for c in configs])
        for step in range(n_steps + 1):
            area = np.clip(_scheduled_area(orifice, step * dt, _schedule_state(state, params)), lowest, highest)
            states[step], commands[step, :, 0] = state, area
            if step < n_steps:
                integrate.advance(integrate.DROP_TEST, state, params, commands[step], dt, first.max_substep)
    check_finite(states, "drop_test", "a non-finite state")
    time = np.arange(n_steps + 1) * dt
    return [_drop_trajectory(time, states[:, i], params[i], commands[:, i], configs[i]) for i in range(len(configs))]


def _scalar(value):
    """A 0-d array as its number (the checks take numbers); anything else as it is."""
    return value.item() if isinstance(value, np.ndarray) and value.ndim == 0 else value


def _scheduled_area(orifice: OrificeSchedule, time: float, state: Mapping[str, np.ndarray]) -> np.ndarray:
    """``orifice(time, state)`` as ``(N,)`` areas, refused unless finite and one area or one per drop: a NaN
    would otherwise be integrated and reported at the end as a diverged plant."""
    size = len(state["stroke"])
    try:
        area = np.asarray(orifice(time, state), dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"orifice(t, state) must return areas (m²); at t = {time!r} s: {error}") from None
    if area.shape not in ((), (1,), (size,)) or not np.all(np.isfinite(area)):
        raise ValueError(
            f"orifice(t, state) must return one finite area, or one per drop ({size}), in m²; "
            f"at t = {time!r} s it returned {area!r} of shape {area.shape}"
        )
    return np.broadcast_to(area, (size,))


def _schedule_state(state: np.ndarray, params: np.ndarray) -> dict:
    stroke, stroke_rate, *_, tire = dp.drop_forces(state, params, state[:, dp.AREA : dp.AREA + 1])
    return {
        "stroke": stroke,
        "stroke_rate": stroke_rate,
        "tire_deflection": state[:, dp.Z2].copy(),
        "tire_deflection_rate": state[:, dp.V2].copy(),
        "orifice_area": state[:, dp.AREA].copy(),
        "ground_force": tire,
    }


def _drop_trajectory(time, states, params, commands, config) -> Trajectory:
    stroke, stroke_rate, gas, hydraulic, friction, stop, tire, drag, ground_speed = dp.drop_loads(
        states, params, commands
    )
    strut = gas + hydraulic + friction + stop
    series = {
        "stroke": stroke,
        "stroke_rate": stroke_rate,
        "tire_deflection": states[:, dp.Z2],
        "tire_deflection_rate": states[:, dp.V2],
        "sprung_position": states[:, dp.Z1],
        "sprung_velocity": states[:, dp.V1],
        "unsprung_position": states[:, dp.Z2],
        "unsprung_velocity": states[:, dp.V2],
        "gas_force": gas,
        "orifice_force": hydraulic,
        "friction_force": friction,
        "stop_force": stop,
        "strut_force": strut,
        "ground_force": tire,
        "gas_pressure": gas / params[st.PISTON_AREA],
        "orifice_area": dp.valve_area(states, params, commands),
        "orifice_command": commands[:, 0].copy(),
        "absorbed_energy": states[:, dp.ABSORBED],
        "energy_residual": dp.drop_energy_residual(states, params),
    }
    in_service = None
    if config.in_service:
        upper, lower = st.bearing_loads(stroke, drag, params)
        bearing = st.friction_force(
            stroke_rate,
            params[st.BEARING_FRICTION] * (np.abs(upper) + np.abs(lower)),
            1.0,
            params[st.FRICTION_CUTOFF_SPEED],
            params[st.FRICTION_DUAL],
        )
        in_service = {
            "gas_temperature": states[:, dp.GAS_TEMPERATURE],
            "wheel_speed": states[:, dp.WHEEL_SPEED],
            "ground_speed": ground_speed,
            "drag_force": drag,
            "fore_aft_deflection": states[:, dp.FORE_AFT],
            "fore_aft_rate": states[:, dp.FORE_AFT_RATE],
            "drag_work": states[:, dp.DRAG_WORK],
            "upper_bearing_load": upper,
            "lower_bearing_load": lower,
            "bearing_friction_force": bearing,
        }
        series.update(in_service)
    figures = metrics.drop_metrics(
        time, stroke, stroke_rate, strut, tire, states[:, dp.Z2], config, series if in_service else None
    )
    return Trajectory(time=time, series=series, metrics=figures)


def thermal_exponent(config: DropTestConfig, thermal_time_constant: float) -> float:
    """Effective exponent (:func:`gear_env.metrics.effective_exponent`) of ``config``'s passive drop with the
    thermal gas at ``thermal_time_constant`` (s)."""
    strut = replace(config.strut, thermal_time_constant=float(thermal_time_constant))
    return drop_test(replace(config, strut=strut)).metrics["effective_exponent"]


def calibrate_thermal_time_constant(
    config: DropTestConfig | None = None, target: float = 1.1, bracket: tuple[float, float] = (1e-4, 100.0)
) -> float:
    """The thermal time constant ``τ_th`` (s) at which a passive drop's effective exponent is ``target``.

    MODEL.md 8.2: ``τ_th`` is calibrated so that the seed drop's first compression has the paper's
    exponent 1.1.  ``config`` defaults to that drop, :data:`gear_env.presets.F15_DROP_TEST` (10 ft/s,
    no lift, the paper's strut) with the thermal gas; the root of
    ``thermal_exponent(config, τ) − target`` is found by Brent's method over ``log10 τ`` in
    ``bracket`` (the exponent rises from 1 at ``τ → 0``, isothermal, toward ``γ`` at ``τ → ∞``).
    Needs SciPy.  The value in :data:`gear_env.presets.IN_SERVICE_THERMAL_TIME_CONSTANT` is::

        python -c "from gear_env.simulate.drop import calibrate_thermal_time_constant as c; print(repr(c()))"
    """
    from scipy.optimize import brentq

    config = presets.F15_DROP_TEST if config is None else config
    low, high = (math.log10(value) for value in bracket)
    log_tau = brentq(lambda x: thermal_exponent(config, 10.0**x) - target, low, high, xtol=1e-13, rtol=1e-14)
    return 10.0**log_tau
