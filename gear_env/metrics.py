"""Figures of merit of a drop test (MODEL.md sections 3 and 8) and of a retraction (section 6).

The names here are the package's vocabulary: the simulation functions, the
environments' ``info["metrics"]`` and the benchmark all use them.
"""

import math
from collections.abc import Mapping

import numpy as np

from gear_env.params._checks import finite
from gear_env.params.drop import DropTestConfig
from gear_env.params.retraction import RetractionConfig

#: Half-width of the band around the static ground load that counts as settled, in weights.
SETTLING_BAND = 0.05


def ideal_peak_force(config: DropTestConfig) -> float:
    """The floor no controller can beat: a flat strut force over the whole stroke (N).

    A constant force ``F`` that strokes the strut to ``max_stroke`` while the
    tire deflects ``F/k_t`` in series must absorb the touchdown kinetic energy
    plus the net work of gravity and lift over that travel::

        F·(s_max + F/k_t) = ½(M + m)·v_td² + (1 − λ)(M + m)·g·(s_max + F/k_t)

    a quadratic in ``F`` whose positive root is returned.  (Approximate, as in
    MODEL.md: it ignores the wheel's own dynamics and the gas preload.)

    This is the **loose** floor of MODEL.md section 3: it books the tire as if it
    absorbed ``F·δ`` where a spring holds ``½·F·δ``.  The tight bound is
    :func:`flat_force_bound`.
    """
    drop = config.drop
    k = config.tire.stiffness
    s = config.strut.max_stroke
    energy = 0.5 * drop.total_mass * drop.touchdown_speed**2
    net_weight = (1.0 - drop.lift_ratio) * drop.weight
    # F²/k + F·(s − W'/k) − (E + W'·s) = 0
    b = s - net_weight / k
    c = energy + net_weight * s
    return 0.5 * k * (-b + math.sqrt(b * b + 4.0 * c / k))


def flat_force_bound(config: DropTestConfig, stroke_reserve: float = 0.0) -> float:
    """The tight flat-force bound on the peak ground force (N), MODEL.md section 3.

    A flat strut force ``F`` over the stroke ``s_u = s_max·(1 − stroke_reserve)`` the controller
    allows itself, with the tire a spring in series (massless wheel, no gas preload limit, ideal
    valve), absorbs the drop's energy when::

        F·s_u + F²/(2·k_t) = ½(M + m)·v_td² + (1 − λ)(M + m)·g·(s_u + F/k_t)

    a quadratic in ``F`` whose positive root is returned.  2.285 W at the seed drop, 2.341 W with
    a 5 % stroke reserve; 1.223 W and 1.706 W at the FAR 25 limit and reserve drops.
    """
    finite("stroke_reserve", stroke_reserve)
    if not 0.0 <= stroke_reserve < 1.0:
        raise ValueError(f"stroke_reserve must lie in [0, 1), got {stroke_reserve!r}")
    drop = config.drop
    k = config.tire.stiffness
    s = config.strut.max_stroke * (1.0 - stroke_reserve)
    energy = 0.5 * drop.total_mass * drop.touchdown_speed**2
    net_weight = (1.0 - drop.lift_ratio) * drop.weight
    # F²/(2k) + F·(s − W'/k) − (E + W'·s) = 0
    b = s - net_weight / k
    c = energy + net_weight * s
    return k * (-b + math.sqrt(b * b + 2.0 * c / k))


def first_contact(tire_deflection: np.ndarray) -> int:
    """Index of the first sample with the tire deflected (contact); the series' length if it never is."""
    contact = tire_deflection > 0.0
    return int(np.argmax(contact)) if contact.any() else len(contact)


def first_compression_end(stroke_rate: np.ndarray, start: int = 0) -> int:
    """Index of the first stroke maximum at or after sample ``start``: where the stroke rate first turns from
    positive to not (the last index if it never does).

    Give ``start`` as the :func:`first_contact` of a drop from a height: in the free fall the strut rests on its
    stop and its rate swings about 0 by round-off (±1e-14 m/s), which would count as a turn.
    """
    positive = stroke_rate[start:] > 0.0
    turns = np.flatnonzero(positive[:-1] & ~positive[1:])
    return start + int(turns[0] + 1) if turns.size else len(stroke_rate) - 1


def strut_efficiency(stroke: np.ndarray, strut_force: np.ndarray, stroke_rate: np.ndarray, contact: int = 0) -> float:
    """``η = ∫F_strut ds / (F_strut,max · s_peak)`` over the first compression (-), which ends at the first
    stroke maximum after sample ``contact`` (:func:`first_compression_end`)."""
    end = first_compression_end(stroke_rate, contact) + 1
    s, f = stroke[:end], strut_force[:end]
    peak_force, peak_stroke = float(np.max(f)), float(s[-1])
    if peak_force <= 0.0 or peak_stroke <= 0.0:
        return 0.0
    return float(np.trapezoid(f, s) / (peak_force * peak_stroke))


def settling_time(time: np.ndarray, ground_force: np.ndarray, config: DropTestConfig) -> float:
    """First time after which the ground force stays within ±5 % W of ``(1 − λ)·W`` (s).

    ``nan`` when the run ends outside the band.
    """
    weight = config.drop.weight
    outside = np.abs(ground_force - (1.0 - config.drop.lift_ratio) * weight) > SETTLING_BAND * weight
    if outside[-1]:
        return math.nan
    last_outside = np.flatnonzero(outside)
    return float(time[last_outside[-1] + 1]) if last_outside.size else float(time[0])


def _crossing(time: np.ndarray, values: np.ndarray, start: int = 0) -> float:
    """First time at or after sample ``start`` where ``values`` reaches 0 from below (interpolated); NaN if never."""
    reached = np.flatnonzero(values[start:] >= 0.0)
    if not reached.size:
        return math.nan
    i = start + int(reached[0])
    if i == 0 or values[i - 1] >= 0.0:
        return float(time[i])
    fraction = -values[i - 1] / (values[i] - values[i - 1])
    return float(time[i - 1] + fraction * (time[i] - time[i - 1]))


def touchdown_time(time: np.ndarray, tire_deflection: np.ndarray) -> float:
    """First instant of tire contact (s), interpolated where the deflection crosses 0; NaN if never."""
    return _crossing(time, tire_deflection)


def spin_up_time(
    time: np.ndarray,
    wheel_speed: np.ndarray,
    ground_speed: np.ndarray,
    tire_deflection: np.ndarray,
    rolling_radius: float,
    fraction: float = 0.98,
) -> float:
    """Time from touchdown until the wheel first rolls at ``ω·R ≥ 0.98·u`` (s), MODEL.md 8.5.

    Both instants are interpolated linearly between samples.  NaN if the tire never touches,
    the wheel never spins up, or there is no forward speed.
    """
    touchdown = touchdown_time(time, tire_deflection)
    if math.isnan(touchdown) or not np.any(ground_speed > 0.0):
        return math.nan
    first = int(np.searchsorted(time, touchdown))
    reached = _crossing(time, wheel_speed * rolling_radius - fraction * ground_speed, max(first - 1, 0))
    return reached - touchdown


def effective_exponent(
    stroke: np.ndarray, stroke_rate: np.ndarray, gas_pressure: np.ndarray, config: DropTestConfig, contact: int = 0
) -> float:
    """``ln(P_max/P_0)/ln(V_g/V_min)`` over the first compression (-), MODEL.md 8.2; it ends at the first
    stroke maximum after sample ``contact`` (:func:`first_compression_end`).

    ``P_0`` and ``V_g`` are the gas's charge on the day (``P_ext·T_a/T_s``, ``V_ext + ΔV``),
    ``V_min = V_g − A_a·s_peak``.  The polytropic gas gives its exponent ``n``.
    """
    end = first_compression_end(stroke_rate, contact) + 1
    strut = config.strut
    volume = strut.gas_volume
    peak_stroke = float(np.max(stroke[:end]))
    if peak_stroke <= 0.0:
        return math.nan
    ratio = float(np.max(gas_pressure[:end])) / strut.charged_pressure(config.drop.ambient_temperature)
    return math.log(ratio) / math.log(volume / (volume - strut.piston_area * peak_stroke))


#: The series :func:`drop_metrics` needs for the in-service figures (SI).
IN_SERVICE_SERIES = (
    "gas_pressure",
    "gas_temperature",
    "drag_force",
    "wheel_speed",
    "ground_speed",
    "fore_aft_deflection",
)


def in_service_metrics(
    time: np.ndarray,
    stroke: np.ndarray,
    stroke_rate: np.ndarray,
    tire_deflection: np.ndarray,
    series: Mapping[str, np.ndarray],
    config: DropTestConfig,
) -> dict:
    """The in-service figures (MODEL.md section 8) from the :data:`IN_SERVICE_SERIES` of ``series``.

    Keys: ``peak_drag_force`` (N, the largest ``|F_x|``) and ``peak_drag_force_W``,
    ``spin_up_time`` (s, :func:`spin_up_time`), ``peak_fore_aft_deflection`` (m, largest ``|x|``),
    ``peak_gas_temperature`` (K), ``effective_exponent`` (-, :func:`effective_exponent`).
    """
    missing = [name for name in IN_SERVICE_SERIES if name not in series]
    if missing:
        raise ValueError(f"in-service metrics need the series {', '.join(missing)}")
    peak_drag = float(np.max(np.abs(series["drag_force"])))
    return {
        "peak_drag_force": peak_drag,
        "peak_drag_force_W": peak_drag / config.drop.weight,
        "spin_up_time": spin_up_time(
            time, series["wheel_speed"], series["ground_speed"], tire_deflection, config.tire.rolling_radius
        ),
        "peak_fore_aft_deflection": float(np.max(np.abs(series["fore_aft_deflection"]))),
        "peak_gas_temperature": float(np.max(series["gas_temperature"])),
        "effective_exponent": effective_exponent(
            stroke, stroke_rate, series["gas_pressure"], config, first_contact(tire_deflection)
        ),
    }


def _over_floor(peak: float, floor: float) -> float:
    """``peak / floor``; NaN for a drop with nothing to absorb (a zero floor: full lift, no sink rate)."""
    return peak / floor if floor > 0.0 else math.nan


def drop_metrics(
    time: np.ndarray,
    stroke: np.ndarray,
    stroke_rate: np.ndarray,
    strut_force: np.ndarray,
    ground_force: np.ndarray,
    tire_deflection: np.ndarray,
    config: DropTestConfig,
    in_service: Mapping[str, np.ndarray] | None = None,
) -> dict:
    """All drop-test figures, SI and in weights ``W = (M + m)·g``.

    Keys: ``peak_ground_force`` (N), ``peak_strut_force`` (N), ``max_stroke`` (m),
    ``efficiency`` (-), ``bottomed`` (the stroke passed ``max_stroke``),
    ``bounced`` (the tire left the ground after first contact),
    ``settling_time`` (s, :func:`settling_time`), ``ideal_peak_force`` (N, the
    loose floor :func:`ideal_peak_force`), and ``weight`` (N),
    ``peak_ground_force_W``, ``peak_strut_force_W``, ``ideal_ratio`` (peak ground
    force over the loose floor), ``bound_ratio`` (peak ground force over the tight
    bound :func:`flat_force_bound` of this drop's config, with the whole stroke:
    1.0 is the flat strut force no controller can beat); both ratios are NaN for a
    drop with nothing to absorb (full lift and no sink rate, a zero floor).  Given ``in_service``, a
    mapping with the :data:`IN_SERVICE_SERIES`, also :func:`in_service_metrics`'
    keys; :func:`gear_env.simulate.drop_test` passes them when the config's
    in-service physics is on (``config.in_service``), so a v0 drop reports what it
    reported before section 8.
    """
    weight = config.drop.weight
    contact = tire_deflection > 0.0
    touchdown = first_contact(tire_deflection)
    peak_ground = float(np.max(ground_force))
    peak_strut = float(np.max(strut_force))
    ideal = ideal_peak_force(config)
    return {
        "peak_ground_force": peak_ground,
        "peak_strut_force": peak_strut,
        "max_stroke": float(np.max(stroke)),
        "efficiency": strut_efficiency(stroke, strut_force, stroke_rate, touchdown),
        "bottomed": bool(np.max(stroke) > config.strut.max_stroke),
        "bounced": bool(contact.any() and not contact[touchdown:].all()),
        "settling_time": settling_time(time, ground_force, config),
        "ideal_peak_force": ideal,
        "weight": weight,
        "peak_ground_force_W": peak_ground / weight,
        "peak_strut_force_W": peak_strut / weight,
        "ideal_ratio": _over_floor(peak_ground, ideal),
        "bound_ratio": _over_floor(peak_ground, flat_force_bound(config)),
    } | (
        {} if in_service is None else in_service_metrics(time, stroke, stroke_rate, tire_deflection, in_service, config)
    )


def retraction_metrics(time, series, config: RetractionConfig, lock_limit: float | None = None) -> dict:
    """Figures of merit of a retraction from its ``angle``, ``actuator_force`` and ``stroke`` series.

    ``retraction_time`` (s, first time ``θ`` reaches ``θ_up``, interpolated; NaN
    if never), ``reached_uplock`` (bool), ``peak_actuator_force`` (N, largest
    ``|F|`` up to the up-lock, or over the run), ``final_angle`` (rad) and
    ``retraction_work`` (J, ``∫F dy`` up to the up-lock, trapezoidal).  With a
    ``peak_lock_torque`` series (the latched up-lock of MODEL.md section 9, its
    running peak held within the integration), also ``peak_lock_torque`` (N·m,
    over the whole run), ``lock_torque_limit`` (N·m: ``lock_limit``, by default the hook's design limit
    :func:`gear_env.physics.retraction.lock_torque_limit` of ``config``) and ``lock_overload``
    (``True`` when the peak is above that limit).
    """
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
    result = {
        "retraction_time": retraction_time,
        "reached_uplock": bool(crossed.size),
        "peak_actuator_force": float(np.abs(force).max()),
        "final_angle": float(angle[-1]),
        "retraction_work": work,
    }
    if "peak_lock_torque" in series:
        from gear_env.physics.retraction import lock_torque_limit  # the physics imports the params, not this module

        peak = float(np.max(series["peak_lock_torque"]))
        limit = lock_torque_limit(config) if lock_limit is None else float(lock_limit)
        result.update(peak_lock_torque=peak, lock_torque_limit=limit, lock_overload=bool(peak > limit))
    return result
