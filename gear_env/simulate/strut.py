"""The strut's own loading conditions (MODEL.md section 4): :func:`constant_velocity`, :func:`lumped_mass`.

The third condition, the drop test, is :mod:`gear_env.simulate.drop`; its old
path here (``gear_env.simulate.strut.drop_test``, ...) is a deprecated alias.
"""

import numpy as np

from gear_env._deprecated import moved
from gear_env.params._checks import count, finite, non_negative, positive, within
from gear_env.params.strut import StrutParams
from gear_env.physics import drop as dp
from gear_env.physics import integrate
from gear_env.physics import strut as st
from gear_env.simulate.trajectory import Trajectory, check_finite

__getattr__ = moved(
    __name__, "gear_env.simulate.drop", ("drop_test", "drop_tests", "OrificeSchedule", "SCHEDULE_STATE")
)


def _check_strut(strut):
    """A :class:`StrutParams`, refused with a ``ValueError`` before anything reads it."""
    if not isinstance(strut, StrutParams):
        raise ValueError(f"strut must be a StrutParams, got {strut!r}")


def _check_orifice(orifice_area):
    """``None`` (the strut's own) or a positive area (m²)."""
    if orifice_area is not None:
        positive("orifice_area", orifice_area)


def constant_velocity(
    strut: StrutParams, stroke_rate: float, orifice_area: float | None = None, n_points: int = 200
) -> Trajectory:
    """Condition 1: the strut compressed at a constant rate from 0 to ``max_stroke``.

    With ``ṡ`` constant the orifice force is constant; the gas spring, and the
    seal friction proportional to it, vary with the stroke (the paper's Fig. 11).
    The gas starts at its service temperature; with the thermal gas
    (``strut.thermal_time_constant``, MODEL.md 8.2) its temperature is integrated
    along the stroke (:data:`gear_env.physics.integrate.GAS_STROKE`, RK4 with at
    least 20 sub-steps per point).

    Returns:
        A :class:`Trajectory` with series ``stroke`` (m), ``stroke_rate`` (m/s),
        ``gas_force``, ``orifice_force``, ``friction_force``, ``strut_force`` (N)
        and ``gas_pressure`` (Pa), and with the thermal gas ``gas_temperature`` (K);
        metrics ``peak_strut_force`` (N).
    """
    _check_strut(strut)
    positive("stroke_rate", stroke_rate)
    _check_orifice(orifice_area)
    count("n_points", n_points, least=2)
    params = st.pack_strut(strut)
    area = strut.orifice_area if orifice_area is None else orifice_area
    stroke = np.linspace(0.0, strut.max_stroke, n_points)
    rate = np.full_like(stroke, stroke_rate)
    thermal = strut.thermal_time_constant is not None
    if thermal:
        dt = strut.max_stroke / (n_points - 1) / stroke_rate
        start = np.array([[0.0, strut.service_temperature]])
        states = integrate.trajectory(
            integrate.GAS_STROKE, start, params[None], np.array([[stroke_rate]]), dt, dt / 20.0, n_points - 1
        )
        check_finite(states, "constant_velocity", "a non-finite gas temperature")
        temperature = states[:, 0, st.GAS_STROKE_TEMPERATURE]
    else:
        temperature = np.full_like(stroke, strut.service_temperature)  # unused by the polytropic gas
    gas, hydraulic, friction, stop = st.strut_forces(stroke, rate, np.full_like(stroke, area), params, temperature, 0.0)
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
    if thermal:
        series["gas_temperature"] = temperature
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
    paper ran RK4 at 0.003 s, which is the default sampling step here;
    ``duration`` is rounded to a whole number of steps (at least one).

    Returns:
        Series ``stroke`` (m), ``stroke_rate`` (m/s), ``acceleration`` (m/s²),
        ``gas_force``, ``orifice_force``, ``friction_force``, ``stop_force``,
        ``strut_force`` (N), ``absorbed_energy`` (J), and with the thermal gas
        ``gas_temperature`` (K); metrics ``max_stroke`` (m),
        ``peak_strut_force`` (N), ``final_stroke`` (m) and ``static_stroke`` (m), where
        the gas force alone carries the net weight.
    """
    _check_strut(strut)
    for name, value in (("mass", mass), ("duration", duration), ("time_step", time_step), ("max_substep", max_substep)):
        positive(name, value)
    if duration < time_step:
        raise ValueError(f"duration must be at least one time_step ({time_step!r} s), got {duration!r}")
    non_negative("sink_rate", sink_rate)
    within("lift_ratio", lift_ratio, 0.0, 1.0)
    _check_orifice(orifice_area)
    params = dp.pack_lumped(strut, mass, lift_ratio)
    area = strut.orifice_area if orifice_area is None else orifice_area
    state = dp.lumped_initial_state(strut, sink_rate)[None]
    command = np.array([[area]])
    params = params[None]
    n_steps = int(round(duration / time_step))
    states = integrate.trajectory(integrate.LUMPED_MASS, state, params, command, time_step, max_substep, n_steps)
    check_finite(states, "lumped_mass", "a non-finite state")
    states = states[:, 0]
    stroke, rate = states[:, dp.STROKE], states[:, dp.STROKE_RATE]
    temperature = states[:, dp.LUMPED_GAS_TEMPERATURE]
    gas, hydraulic, friction, stop = st.strut_forces(
        stroke, rate, np.full_like(stroke, area), params[0], temperature, 0.0
    )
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
    if strut.thermal_time_constant is not None:
        series["gas_temperature"] = temperature
    result = {
        "max_stroke": float(stroke.max()),
        "peak_strut_force": float(total.max()),
        "final_stroke": float(stroke[-1]),
        "static_stroke": static_stroke(strut, (1.0 - lift_ratio) * mass * dp.units.STANDARD_GRAVITY),
    }
    return Trajectory(time=np.arange(n_steps + 1) * time_step, series=series, metrics=result)


def static_stroke(strut: StrutParams, load: float, ambient_temperature: float | None = None) -> float:
    """Stroke (m) where the gas force alone equals ``load`` (N): ``F_gas(s) = load``.

    Inverts the polytropic law in closed form, ``s = (V_g/A_a)·(1 − (P_0·A_a/load)^(1/n))``, with the
    gas's charge on the day (MODEL.md 8.3: ``V_g = V_ext + ΔV``, ``P_0 = P_ext·T_a/T_s``;
    ``ambient_temperature`` None is the service temperature).  The thermal gas at rest is at the
    ambient temperature: isothermal, ``n = 1``.
    """
    finite("load", load)
    if ambient_temperature is not None:
        positive("ambient_temperature", ambient_temperature)
    preload = strut.charged_preload(ambient_temperature)
    if load <= preload:
        return 0.0
    exponent = strut.polytropic_exponent if strut.thermal_time_constant is None else 1.0
    return strut.gas_volume / strut.piston_area * (1.0 - (preload / load) ** (1.0 / exponent))
