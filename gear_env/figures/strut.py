"""The paper's strut and drop-test figures (Figs. 10, 11, 13–18, 21–26), redrawn from the simulation API.

Every figure reproduces one of the paper's, so it is drawn in the paper's units
(lbf, in, psi, s) and says so on its axes; the simulations themselves run in
SI (:mod:`gear_env.simulate`) and are converted here with :mod:`gear_env.units`
only.  Each ``figNN_*`` function takes an output directory, writes one PNG and
returns its path; :func:`write_all` writes them all.
"""

from functools import lru_cache
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import StrMethodFormatter

from gear_env import metrics, presets, simulate, units
from gear_env.figures._output import save
from gear_env.params.strut import StrutParams
from gear_env.physics.strut import gas_force
from gear_env.simulate.trajectory import Trajectory

#: The paper's sizing: static load and static pressure (MODEL.md section 1).
STATIC_LOAD_LBF = 10_000.0
STATIC_PRESSURE_PSI = 1500.0
#: The static stroke the paper printed for the polytropic case, and the exponent it would need.
PAPER_POLYTROPIC_STROKE_IN = 8.9
PAPER_IMPLIED_EXPONENT = 1.24
#: The paper's drop-test run length (s).
DROP_DURATION = 1.8
#: Stroke rates of the constant-velocity figure (in/s); the components are shown at the middle one.
CONSTANT_VELOCITY_RATES_IN_S = (12.0, 60.0, 120.0)

_THOUSANDS = StrMethodFormatter("{x:,.0f}")
_FRICTION_STYLE = {"single": {"color": "tab:red", "label": "single (Coulomb) friction"}}
_FRICTION_STYLE["dual"] = {"color": "tab:blue", "label": "dual (Coulomb + viscous) friction"}


# --------------------------------------------------------------------------- simulations (cached)


@lru_cache(maxsize=1)
def drop_trajectory() -> Trajectory:
    """The paper's passive 10 ft/s drop (``presets.F15_DROP_TEST``) run for 1.8 s, simulated once."""
    return simulate.drop_test(presets.F15_DROP_TEST, t_end=DROP_DURATION)


@lru_cache(maxsize=2)
def lumped_trajectory(friction_model: str) -> Trajectory:
    """The paper's "test two": 10,000 lb on the strut, base fixed, started at 10 ft/s, 3 s."""
    return simulate.lumped_mass(
        StrutParams(friction_model=friction_model),
        mass=units.from_lb(10_000),
        sink_rate=units.from_ft_per_s(10),
        duration=3.0,
    )


# --------------------------------------------------------------------------- helpers


def _thousands(ax, which: str = "y") -> None:
    (ax.yaxis if which == "y" else ax.xaxis).set_major_formatter(_THOUSANDS)


def _gas_force_lbf(strut: StrutParams, stroke_m: np.ndarray) -> np.ndarray:
    return units.to_lbf(
        gas_force(
            stroke_m, strut.piston_area, strut.extended_pressure, strut.extended_volume, strut.polytropic_exponent
        )
    )


# --------------------------------------------------------------------------- Fig. 10


def fig10_spring_force(out_dir: Path) -> Path:
    """Fig. 10: gas spring force against stroke, static (n = 1.0) and dynamic (n = 1.1)."""
    stroke_in = np.linspace(0.0, 14.0, 400)
    stroke_m = units.from_in(stroke_in)
    load = units.from_lbf(STATIC_LOAD_LBF)
    fig, ax = plt.subplots(figsize=(7.5, 5.0), layout="constrained")
    paper = f"n = {PAPER_IMPLIED_EXPONENT} (would give the paper's {PAPER_POLYTROPIC_STROKE_IN} in)"
    cases = (
        (1.0, "tab:blue", "-", "n = 1.0 (static, isothermal)"),
        (1.1, "tab:red", "-", "n = 1.1 (dynamic, polytropic)"),
        (PAPER_IMPLIED_EXPONENT, "0.55", ":", paper),
    )
    for exponent, color, style, label in cases:
        strut = StrutParams(polytropic_exponent=exponent)
        ax.plot(
            stroke_in,
            _gas_force_lbf(strut, stroke_m),
            color=color,
            ls=style,
            lw=2 if style == "-" else 1.3,
            label=label,
        )
        static_in = units.to_in(simulate.static_stroke(strut, load))
        ax.plot([static_in, static_in], [0.0, STATIC_LOAD_LBF], color=color, ls="--", lw=1)
        ax.plot(static_in, STATIC_LOAD_LBF, "o", color=color, ms=6)
        ax.annotate(
            f"{static_in:.2f} in",
            (static_in, 0.0),
            xytext=(-3, 6),
            textcoords="offset points",
            rotation=90,
            ha="right",
            va="bottom",
            color=color,
            fontsize=9,
        )
    preload = units.to_lbf(StrutParams().preload)
    ax.axhline(preload, color="k", lw=0.8, ls="-.")
    ax.text(13.8, preload - 300, f"preload {preload:,.0f} lbf", fontsize=9, ha="right", va="top")
    ax.axhline(STATIC_LOAD_LBF, color="k", lw=0.8, ls="--")
    ax.text(0.2, STATIC_LOAD_LBF + 300, f"static load {STATIC_LOAD_LBF:,.0f} lbf", fontsize=9, va="bottom")
    ax.text(
        0.2,
        400,
        "Static strokes under 10,000 lbf:\n"
        "10.40 in at n = 1.0, 9.72 in at n = 1.1.\n"
        f"The paper printed {PAPER_POLYTROPIC_STROKE_IN} in for the polytropic\n"
        f"case, which needs n \u2248 {PAPER_IMPLIED_EXPONENT} (see MODEL.md).",
        fontsize=8.5,
        va="bottom",
        bbox={"boxstyle": "round", "fc": "white", "ec": "0.7"},
    )
    ax.set_xlim(0.0, 14.0)
    ax.set_ylim(0.0, None)
    ax.set_xlabel("stroke s (in)")
    ax.set_ylabel("gas spring force (lbf)")
    _thousands(ax)
    ax.set_title("Fig. 10 \u2014 spring force\u2013deflection")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=9)
    return save(fig, out_dir, "fig10_spring_force.png")


# --------------------------------------------------------------------------- Fig. 11


def fig11_constant_velocity(out_dir: Path) -> Path:
    """Fig. 11: strut force against stroke at constant stroke rates, with its components at one rate."""
    strut = StrutParams()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.6), layout="constrained")
    colors = ("tab:green", "tab:orange", "tab:purple")
    for rate_in_s, color in zip(CONSTANT_VELOCITY_RATES_IN_S, colors, strict=True):
        run = simulate.constant_velocity(strut, units.from_in_per_s(rate_in_s))
        left.plot(
            units.to_in(run["stroke"]),
            units.to_lbf(run["strut_force"]),
            color=color,
            lw=2,
            label=f"\u1e61 = {rate_in_s:g} in/s ({rate_in_s / 12:g} ft/s)",
        )
    left.set_title("total strut force at three stroke rates")
    left.legend(fontsize=9, loc="center right")

    rate_in_s = CONSTANT_VELOCITY_RATES_IN_S[1]
    run = simulate.constant_velocity(strut, units.from_in_per_s(rate_in_s))
    stroke_in = units.to_in(run["stroke"])
    for name, label, color, style in (
        ("strut_force", "total", "k", "-"),
        ("gas_force", "gas spring", "tab:blue", "-"),
        ("orifice_force", "orifice (hydraulic)", "tab:orange", "--"),
        ("friction_force", "seal friction", "tab:red", ":"),
    ):
        right.plot(stroke_in, units.to_lbf(run[name]), color=color, ls=style, lw=2, label=label)
    right.set_title(f"components at \u1e61 = {rate_in_s:g} in/s ({rate_in_s / 12:g} ft/s)")
    right.legend(fontsize=9, loc="upper left")
    for ax in (left, right):
        ax.set_xlim(0.0, units.to_in(strut.max_stroke))
        ax.set_ylim(0.0, None)
        ax.set_xlabel("stroke s (in)")
        ax.set_ylabel("force (lbf)")
        _thousands(ax)
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"Fig. 11 \u2014 constant-velocity compression (orifice {units.to_in2(strut.orifice_area):.3f} in\u00b2, "
        f"n = {strut.polytropic_exponent:g}, \u03bc_f = {strut.friction_coefficient:g})"
    )
    return save(fig, out_dir, "fig11_constant_velocity.png")


# --------------------------------------------------------------------------- Figs. 13–18


def fig13_18_lumped_mass(out_dir: Path) -> Path:
    """Figs. 13–18, "test two": single against dual friction, force–stroke and time histories."""
    fig, axes = plt.subplots(2, 2, figsize=(11.0, 8.2), layout="constrained")
    (force_ax, accel_ax), (stroke_ax, rate_ax) = axes
    zoom = force_ax.inset_axes([0.40, 0.42, 0.57, 0.54], zorder=10)
    runs = {model: lumped_trajectory(model) for model in ("single", "dual")}
    for model, run in runs.items():
        style = _FRICTION_STYLE[model]
        t = run.time
        stroke_in = units.to_in(run["stroke"])
        force_lbf = units.to_lbf(run["strut_force"])
        force_ax.plot(stroke_in, force_lbf, lw=1.4, **style)
        zoom.plot(stroke_in, force_lbf, lw=1.2, color=style["color"])
        accel_ax.plot(t, units.to_in(run["acceleration"]), lw=1.4, **style)
        stroke_ax.plot(t, stroke_in, lw=1.6, **style)
        rate_ax.plot(t, units.to_in(run["stroke_rate"]), lw=1.4, **style)
    static_in = units.to_in(runs["dual"].metrics["static_stroke"])

    zoom.axvline(static_in, color="k", lw=0.8, ls=":")
    for ax in (force_ax, zoom):
        ax.axhline(STATIC_LOAD_LBF, color="k", lw=0.8, ls="--")
        _thousands(ax)
        ax.grid(alpha=0.3)
    zoom.set_xlim(8.4, 13.0)
    zoom.set_ylim(6_000.0, 20_000.0)
    zoom.tick_params(labelsize=7.5)
    zoom.patch.set_facecolor("white")
    force_ax.indicate_inset_zoom(zoom, edgecolor="0.4")
    force_ax.set_ylim(0.0, None)
    force_ax.set_xlabel("stroke s (in)")
    force_ax.set_ylabel("strut force (lbf)")
    force_ax.set_title("force\u2013stroke")

    accel_ax.set_xlabel("time (s)")
    accel_ax.set_ylabel("acceleration s\u0308 (in/s\u00b2)")
    accel_ax.set_title("acceleration (Fig. 16)")
    g_in = units.to_in(units.STANDARD_GRAVITY)
    secondary = accel_ax.secondary_yaxis("right", functions=(lambda a: a / g_in, lambda g: g * g_in))
    secondary.set_ylabel("acceleration (g)")
    _thousands(accel_ax)

    stroke_ax.axhline(static_in, color="k", lw=0.8, ls=":")
    stroke_ax.set_xlabel("time (s)")
    stroke_ax.set_ylabel("stroke s (in)")
    stroke_ax.set_title("stroke (Fig. 17)")

    rate_ax.axhline(0.0, color="k", lw=0.6)
    rate_ax.set_xlabel("time (s)")
    rate_ax.set_ylabel("stroke rate \u1e61 (in/s)")
    rate_ax.set_title("velocity (Fig. 18)")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    handles, labels = force_ax.get_legend_handles_labels()
    handles += [
        plt.Line2D([], [], color="k", lw=0.8, ls="--"),
        plt.Line2D([], [], color="k", lw=0.8, ls=":"),
    ]
    labels += ["weight 10,000 lbf", f"static stroke {static_in:.2f} in (n = 1.1)"]
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=9)
    fig.suptitle(
        "Figs. 13\u201318 \u2014 test two: 10,000 lb lumped mass on the strut, base fixed, started at 10 ft/s "
        "(120 in/s), gravity, no lift"
    )
    return save(fig, out_dir, "fig13_18_lumped_mass.png")


# --------------------------------------------------------------------------- Figs. 21–26 (drop test)


def fig21_drop_force_stroke(out_dir: Path) -> Path:
    """Fig. 21: strut and ground force against stroke of the 10 ft/s drop, with the ideal flat-force rectangle."""
    run = drop_trajectory()
    config = presets.F15_DROP_TEST
    stroke_in = units.to_in(run["stroke"])
    end = metrics.first_compression_end(run["stroke_rate"]) + 1
    ideal_lbf = units.to_lbf(metrics.ideal_peak_force(config))
    s_max_in = units.to_in(config.strut.max_stroke)
    weight_lbf = units.to_lbf(run.metrics["weight"])
    fig, ax = plt.subplots(figsize=(8.0, 6.0), layout="constrained")
    ax.plot(
        stroke_in[:end],
        units.to_lbf(run["strut_force"][:end]),
        color="tab:blue",
        lw=2,
        label="strut force, first compression",
    )
    ax.plot(
        stroke_in[:end],
        units.to_lbf(run["ground_force"][:end]),
        color="tab:orange",
        lw=1.2,
        label="ground force, first compression",
    )
    ax.plot(
        stroke_in[end:],
        units.to_lbf(run["strut_force"][end:]),
        color="tab:blue",
        lw=0.8,
        alpha=0.45,
        label=f"strut force, rebound and after (to {DROP_DURATION:g} s)",
    )
    ax.plot(
        stroke_in[end:],
        units.to_lbf(run["ground_force"][end:]),
        color="tab:orange",
        lw=0.8,
        alpha=0.45,
        label="ground force, rebound and after",
    )
    ax.plot(
        [0.0, 0.0, s_max_in, s_max_in],
        [0.0, ideal_lbf, ideal_lbf, 0.0],
        color="k",
        ls="--",
        lw=1.2,
        label=f"ideal flat force {ideal_lbf:,.0f} lbf ({ideal_lbf / weight_lbf:.2f} W) over s_max = {s_max_in:g} in",
    )
    peak = run.metrics["peak_ground_force"]
    i_peak = int(np.argmax(run["ground_force"]))
    ax.plot(stroke_in[i_peak], units.to_lbf(peak), "v", color="tab:orange", ms=7)
    ax.annotate(
        f"peak ground force {units.to_lbf(peak):,.0f} lbf = {run.metrics['peak_ground_force_W']:.2f} W\n"
        f"({run.metrics['ideal_ratio']:.2f} \u00d7 ideal); efficiency \u03b7 = {run.metrics['efficiency']:.2f}",
        (stroke_in[i_peak], units.to_lbf(peak)),
        xytext=(0, 8),
        textcoords="offset points",
        fontsize=9,
        ha="center",
        va="bottom",
    )
    ax.set_xlim(-0.3, s_max_in + 0.7)
    ax.set_ylim(0.0, units.to_lbf(peak) * 1.18)
    ax.set_xlabel("stroke s (in)")
    ax.set_ylabel("force (lbf)")
    _thousands(ax)
    ax.set_title("Fig. 21 \u2014 drop test force\u2013stroke (10 ft/s, no lift, fixed orifice)")
    ax.grid(alpha=0.3)
    fig.legend(loc="outside lower center", ncol=2, fontsize=8.5)
    return save(fig, out_dir, "fig21_drop_force_stroke.png")


def _drop_time_axes(title: str, ylabel: str):
    fig, ax = plt.subplots(figsize=(8.0, 4.4), layout="constrained")
    ax.set_xlim(0.0, DROP_DURATION)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return fig, ax


def fig22_drop_stroke(out_dir: Path) -> Path:
    """Fig. 22: stroke against time of the drop."""
    run = drop_trajectory()
    strut = presets.F15_DROP_TEST.strut
    static_in = units.to_in(
        simulate.static_stroke(strut, presets.F15_DROP_TEST.drop.sprung_mass * units.STANDARD_GRAVITY)
    )
    fig, ax = _drop_time_axes("Fig. 22 \u2014 drop test stroke", "stroke s (in)")
    ax.plot(run.time, units.to_in(run["stroke"]), color="tab:blue", lw=1.8, label="stroke")
    ax.axhline(
        units.to_in(strut.max_stroke),
        color="k",
        ls="-.",
        lw=0.9,
        label=f"s_max = {units.to_in(strut.max_stroke):g} in (bottoming stop)",
    )
    ax.axhline(static_in, color="k", ls="--", lw=0.9, label=f"static stroke {static_in:.2f} in (n = 1.1)")
    ax.set_ylim(-0.5, units.to_in(strut.max_stroke) + 1.5)
    ax.legend(fontsize=9, loc="lower right")
    return save(fig, out_dir, "fig22_drop_stroke.png")


def fig23_drop_ground_force(out_dir: Path) -> Path:
    """Fig. 23: ground (tire) force against time of the drop."""
    run = drop_trajectory()
    weight_lbf = units.to_lbf(run.metrics["weight"])
    fig, ax = _drop_time_axes("Fig. 23 \u2014 drop test ground reaction force", "force (lbf)")
    ax.plot(run.time, units.to_lbf(run["strut_force"]), color="tab:blue", lw=0.9, alpha=0.6, label="strut force")
    ax.plot(run.time, units.to_lbf(run["ground_force"]), color="tab:orange", lw=1.6, label="ground force")
    ax.axhline(weight_lbf, color="k", ls="--", lw=0.9, label=f"weight W = {weight_lbf:,.0f} lbf")
    ax.axhline(
        units.to_lbf(run.metrics["ideal_peak_force"]),
        color="k",
        ls=":",
        lw=0.9,
        label=f"ideal flat force {units.to_lbf(run.metrics['ideal_peak_force']):,.0f} lbf",
    )
    ax.set_ylim(0.0, units.to_lbf(run.metrics["peak_ground_force"]) * 1.1)
    _thousands(ax)
    ax.legend(fontsize=9, loc="upper right")
    return save(fig, out_dir, "fig23_drop_ground_force.png")


def fig24_drop_ground_force_weight(out_dir: Path) -> Path:
    """Fig. 24: ground force as a multiple of the weight ``W = (M + m)·g``."""
    run = drop_trajectory()
    weight = run.metrics["weight"]
    fig, ax = _drop_time_axes(
        "Fig. 24 \u2014 ground force compared to weight", f"ground force / W  (W = {units.to_lbf(weight):,.0f} lbf)"
    )
    ax.axhspan(
        1.0 - metrics.SETTLING_BAND,
        1.0 + metrics.SETTLING_BAND,
        color="tab:green",
        alpha=0.15,
        label=f"\u00b1{metrics.SETTLING_BAND:.0%} settling band",
    )
    ax.plot(run.time, run["ground_force"] / weight, color="tab:orange", lw=1.6, label="ground force / W")
    ax.axhline(1.0, color="k", ls="--", lw=0.9, label="1 W")
    ax.axhline(
        run.metrics["ideal_peak_force"] / weight,
        color="k",
        ls=":",
        lw=0.9,
        label=f"ideal flat force {run.metrics['ideal_peak_force'] / weight:.2f} W",
    )
    settle = run.metrics["settling_time"]
    if np.isfinite(settle):
        ax.axvline(settle, color="tab:green", lw=0.9, label=f"settled at {settle:.2f} s")
    ax.set_ylim(0.0, run.metrics["peak_ground_force_W"] * 1.1)
    ax.legend(fontsize=9, loc="upper right")
    return save(fig, out_dir, "fig24_drop_ground_force_weight.png")


def fig25_drop_gas_pressure(out_dir: Path) -> Path:
    """Fig. 25: gas (air chamber) pressure against time, psi."""
    run = drop_trajectory()
    extended_psi = units.to_psi(presets.F15_DROP_TEST.strut.extended_pressure)
    fig, ax = _drop_time_axes("Fig. 25 \u2014 pressure in the air chamber", "gas pressure (psi)")
    ax.plot(run.time, units.to_psi(run["gas_pressure"]), color="tab:purple", lw=1.6, label="gas pressure")
    ax.axhline(STATIC_PRESSURE_PSI, color="k", ls="--", lw=0.9, label=f"static pressure {STATIC_PRESSURE_PSI:,.0f} psi")
    ax.axhline(extended_psi, color="k", ls="-.", lw=0.9, label=f"extended pressure {extended_psi:,.0f} psi")
    ax.set_ylim(0.0, None)
    _thousands(ax)
    ax.legend(fontsize=9, loc="upper right")
    return save(fig, out_dir, "fig25_drop_gas_pressure.png")


def fig26_drop_pressure_ratio(out_dir: Path) -> Path:
    """Fig. 26: gas pressure over the static pressure (1500 psi)."""
    run = drop_trajectory()
    extended = units.to_psi(presets.F15_DROP_TEST.strut.extended_pressure) / STATIC_PRESSURE_PSI
    fig, ax = _drop_time_axes(
        "Fig. 26 \u2014 air pressure compared to static pressure",
        f"gas pressure / static pressure ({STATIC_PRESSURE_PSI:,.0f} psi)",
    )
    ax.plot(
        run.time,
        units.to_psi(run["gas_pressure"]) / STATIC_PRESSURE_PSI,
        color="tab:purple",
        lw=1.6,
        label="P / P_static",
    )
    ax.axhline(1.0, color="k", ls="--", lw=0.9, label="1 (static)")
    ax.axhline(extended, color="k", ls="-.", lw=0.9, label=f"{extended:g} (fully extended)")
    ax.set_ylim(0.0, None)
    ax.legend(fontsize=9, loc="upper right")
    return save(fig, out_dir, "fig26_drop_pressure_ratio.png")


FIGURES = (
    fig10_spring_force,
    fig11_constant_velocity,
    fig13_18_lumped_mass,
    fig21_drop_force_stroke,
    fig22_drop_stroke,
    fig23_drop_ground_force,
    fig24_drop_ground_force_weight,
    fig25_drop_gas_pressure,
    fig26_drop_pressure_ratio,
)


def write_all(out_dir: Path) -> list[Path]:
    """Write every strut and drop-test figure into ``out_dir`` (created if needed); return the PNG paths."""
    return [figure(Path(out_dir)) for figure in FIGURES]
