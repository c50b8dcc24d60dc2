"""The paper's three strut loading conditions (MODEL.md section 4)."""

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from gear_env import metrics
from gear_env.params.drop import DropTestConfig
from gear_env.params.strut import StrutParams
from gear_env.physics import drop as dp
from gear_env.physics import integrate
from gear_env.physics import strut as st
from gear_env.simulate.trajectory import Trajectory

#: An orifice schedule: ``area = schedule(time, state)``; ``state`` maps the names of
#: :data:`SCHEDULE_STATE` to arrays of shape ``(N,)`` (SI), one entry per drop.
OrificeSchedule = Callable[[float, Mapping[str, np.ndarray]], float | np.ndarray]

SCHEDULE_STATE = ("stroke", "stroke_rate", "tire_deflection", "tire_deflection_rate", "orifice_area", "ground_force")


def constant_velocity(
    strut: StrutParams, stroke_rate: float, orifice_area: float | None = None, n_points: int = 200
) -> Trajectory:
    """Condition 1: the strut compressed at a constant rate from 0 to ``max_stroke``.

    With ``ṡ`` constant the orifice force is constant; the gas spring, and the
    seal friction proportional to it, vary with the stroke (the paper's Fig. 11).

    Returns:
        A :class:`Trajectory` with series ``stroke`` (m), ``stroke_rate`` (m/s),
        ``gas_force``, ``orifice_force``, ``friction_force``, ``strut_force`` (N)
        and ``gas_pressure`` (Pa); metrics ``peak_strut_force`` (N).
    """
    if not stroke_rate > 0.0:
        raise ValueError(f"stroke_rate must be positive, got {stroke_rate!r}")
    params = st.pack_strut(strut)
    area = strut.orifice_area if orifice_area is None else orifice_area
    stroke = np.linspace(0.0, strut.max_stroke, n_points)
    rate = np.full_like(stroke, stroke_rate)
    gas, hydraulic, friction, stop = st.strut_forces(stroke, rate, np.full_like(stroke, area), params)
    total = gas + hydraulic + friction + stop
    pressure = gas / strut.piston_area
    series = {
        "stroke": stroke,
        "stroke_rate": rate,
        "gas_force": gas,
        "orifice_force": hydraulic,
        "friction_force": friction,
        "strut_force": total,
        "gas_pressure": pressure,
    }
    return Trajectory(time=stroke / stroke_rate, series=series, metrics={"peak_strut_force": float(total.max())})


def lumped_mass(
    strut: StrutParams,
    mass: float,
    sink_rate: float,
    lift_ratio: float = 0.0,
    orifice_area: float | None = None,
    duration: float = 3.0,
    time_step: float = 0.003,
    max_substep: float = 2.0e-4,
) -> Trajectory:
    """Condition 2 ("test two"): one mass on the strut, base fixed, started at ``ṡ = sink_rate``.

    Gravity acts on the mass, lift ``lift_ratio·mass·g`` against it.  The
    paper ran RK4 at 0.003 s, which is the default sampling step here.

    Returns:
        Series ``stroke`` (m), ``stroke_rate`` (m/s), ``acceleration`` (m/s²),
        ``gas_force``, ``orifice_force``, ``friction_force``, ``stop_force``,
        ``strut_force`` (N), ``absorbed_energy`` (J); metrics ``max_stroke`` (m),
        ``peak_strut_force`` (N), ``final_stroke`` (m) and ``static_stroke`` (m), where
        the gas force alone carries the net weight.
    """
    params = dp.pack_lumped(strut, mass, lift_ratio)
    area = strut.orifice_area if orifice_area is None else orifice_area
    state = np.array([[0.0, sink_rate, 0.0]])
    command = np.array([[area]])
    params = params[None]
    n_steps = int(round(duration / time_step))
    states = integrate.trajectory(integrate.LUMPED_MASS, state, params, command, time_step, max_substep, n_steps)
    _check_finite(states, "lumped_mass")
    states = states[:, 0]
    stroke, rate = states[:, dp.STROKE], states[:, dp.STROKE_RATE]
    gas, hydraulic, friction, stop = st.strut_forces(stroke, rate, np.full_like(stroke, area), params[0])
    total = gas + hydraulic + friction + stop
    derivative = np.empty_like(states)
    dp.lumped_derivatives(states, params[0], np.broadcast_to(command[0], (len(states), 1)), derivative)
    series = {
        "stroke": stroke,
        "stroke_rate": rate,
        "acceleration": derivative[:, dp.STROKE_RATE],
        "gas_force": gas,
        "orifice_force": hydraulic,
        "friction_force": friction,
        "stop_force": stop,
        "strut_force": total,
        "absorbed_energy": states[:, dp.LUMPED_ABSORBED],
    }
    result = {
        "max_stroke": float(stroke.max()),
        "peak_strut_force": float(total.max()),
        "final_stroke": float(stroke[-1]),
        "static_stroke": static_stroke(strut, (1.0 - lift_ratio) * mass * dp.units.STANDARD_GRAVITY),
    }
    return Trajectory(time=np.arange(n_steps + 1) * time_step, series=series, metrics=result)


def static_stroke(strut: StrutParams, load: float) -> float:
    """Stroke (m) where the gas force alone equals ``load`` (N): ``F_gas(s) = load``.

    Inverts the polytropic law in closed form, ``s = (V_ext/A_a)·(1 − (P_ext·A_a/load)^(1/n))``.
    """
    if load <= strut.preload:
        return 0.0
    return (
        strut.extended_volume / strut.piston_area * (1.0 - (strut.preload / load) ** (1.0 / strut.polytropic_exponent))
    )


def drop_test(
    config: DropTestConfig, orifice: float | OrificeSchedule | None = None, t_end: float | None = None
) -> Trajectory:
    """Condition 3: the two-mass drop test (MODEL.md section 3).

    Args:
        config: the strut, tire, drop condition and time steps.
        orifice: ``None`` for the passive strut (``strut.orifice_area``, no valve);
            a number for another fixed orifice; or a schedule
            ``area = orifice(t, state)`` of time and state (see
            :data:`SCHEDULE_STATE`; arrays of shape ``(1,)`` here), evaluated once
            per ``time_step`` and held, clipped to
            ``[orifice_area_min, orifice_area_max]``, reaching the orifice
            through the valve lag ``valve_time_constant``.
        t_end: simulated time (s); ``config.duration`` by default.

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
    first = configs[0]
    for config in configs:
        for name in ("time_step", "max_substep") + (("duration",) if t_end is None else ()):
            if getattr(config, name) != getattr(first, name):
                raise ValueError(
                    f"all configs must share {name}: {getattr(config, name)!r} != {getattr(first, name)!r}"
                )
    duration = first.duration if t_end is None else t_end
    if not duration > 0.0:
        raise ValueError(f"t_end must be positive, got {t_end!r}")
    dt, n_steps = first.time_step, int(round(duration / first.time_step))
    params = np.stack([dp.pack_drop(config) for config in configs])
    lowest, highest = params[:, st.ORIFICE_AREA_MIN], params[:, st.ORIFICE_AREA_MAX]
    if orifice is None:
        fixed = params[:, st.ORIFICE_AREA]
    elif callable(orifice):
        fixed = None
    else:
        fixed = np.full(len(configs), float(orifice))
        if not np.all(fixed > 0.0):
            raise ValueError(f"orifice area must be positive, got {orifice!r}")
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
            named = _schedule_state(state, params)
            area = np.clip(
                np.broadcast_to(np.asarray(orifice(step * dt, named), dtype=float), (len(configs),)), lowest, highest
            )
            states[step], commands[step, :, 0] = state, area
            if step < n_steps:
                integrate.advance(integrate.DROP_TEST, state, params, commands[step], dt, first.max_substep)
    _check_finite(states, "drop_test")
    time = np.arange(n_steps + 1) * dt
    return [_drop_trajectory(time, states[:, i], params[i], commands[:, i], configs[i]) for i in range(len(configs))]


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
    stroke, stroke_rate, gas, hydraulic, friction, stop, tire = dp.drop_forces(states, params, commands)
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
    figures = metrics.drop_metrics(time, stroke, stroke_rate, strut, tire, states[:, dp.Z2], config)
    return Trajectory(time=time, series=series, metrics=figures)


def _check_finite(states: np.ndarray, where: str) -> None:
    if not np.all(np.isfinite(states)):
        raise FloatingPointError(f"{where}: the integration produced a non-finite state")
