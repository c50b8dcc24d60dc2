"""Every target the benchmark checks, as records: :class:`TargetResult`.

Two kinds, both computed from the benchmark's rows (``{"env", "suite", "controller", <figures>}``):

* the classical controllers' targets of each environment (:func:`drop_targets`, :func:`retraction_targets`,
  :func:`actuator_targets`: each environment's ``EnvBench.targets``), checked on every run, and DropTest's
  in-service contest (:func:`contest_targets`) on the normalized scores;
* the trained agents' targets (:func:`agent_targets`), for the controllers named ``agent:<label>``: DropTest
  against the best fixed orifice and the semi-active laws, Retraction against the PID.

A check returns one record per target it can evaluate (none where the rows it needs are missing).  The
benchmark prints them (:func:`format_target`) and ``agents.ship`` keeps those of the suites it was asked for
(:attr:`TargetResult.suite`).
"""

from collections.abc import Iterable, Iterator
from dataclasses import asdict, dataclass

from gear_env import presets
from gear_env.registry import spec

__all__ = [
    "CONTEST_MARGIN",
    "CONTEST_SUITE",
    "DROP_MONTE_CARLO_GAIN",
    "DROP_NOMINAL_GAIN",
    "ROBUST",
    "SEMI_ACTIVE",
    "V0_DESIGNED",
    "TARGET_BASELINES",
    "TargetResult",
    "actuator_targets",
    "agent_targets",
    "contest_targets",
    "drop_targets",
    "format_target",
    "retraction_targets",
]


@dataclass(frozen=True)
class TargetResult:
    """The result of one target check.

    Attributes:
        env: the environment (``"DropTest"``).
        suite: the suite the target is checked on (``"nominal"``, ``"monte_carlo"``...).
        controller: the controller the target is about (for "the best semi-active controller", the best one).
        target: what is required, one line (``"nominal: metering pin >= 5 % below ..."``).
        holds: whether it is met.
        detail: the figures behind the verdict, one line.
    """

    env: str
    suite: str
    controller: str
    target: str
    holds: bool
    detail: str

    def as_dict(self) -> dict:
        """``{"target", "holds", "detail", "env", "suite", "controller"}`` (JSON-able; ``train.json``'s keys first)."""
        record = asdict(self)
        return {key: record.pop(key) for key in ("target", "holds", "detail")} | record

    def __iter__(self) -> Iterator:
        """Unpacks as ``(target, holds, detail)``, the triple the checks returned before they returned records
        (deprecated: read the attributes)."""
        return iter((self.target, self.holds, self.detail))


def format_target(result: TargetResult, markdown: bool = False, env: bool = True) -> str:
    """One target as the benchmark prints it: ``[PASS] env: target`` and the detail indented below it, or the
    Markdown check-list item of ``results.md`` (``* [x] env: target: detail``); ``env=False`` leaves out the
    environment's name (one environment's report)."""
    where = f"{result.env}: " if env else ""
    if markdown:
        return f"* [{'x' if result.holds else ' '}] {where}{result.target}: {result.detail}"
    return f"  [{'PASS' if result.holds else 'FAIL'}] {where}{result.target}\n         {result.detail}"


def _row(rows, env, suite, controller):
    return next((r for r in rows if r["env"] == env and r["suite"] == suite and r["controller"] == controller), None)


# DropTest --------------------------------------------------------------------------------------------------

#: The semi-active (feedback) controllers of the DropTest targets.
SEMI_ACTIVE = ("force_tracking", "skyhook", "lqr")


def drop_targets(rows: list[dict]) -> list[TargetResult]:
    """The DropTest targets against the best fixed orifice (``passive``): the metering pin at least 5 % below it on
    the nominal drop, the best semi-active controller 10 % below it (nominal) and 15 % (Monte-Carlo mean)."""
    env = "DropTest"
    out = []
    base = _row(rows, env, "nominal", "passive")
    pin = _row(rows, env, "nominal", "metering_pin")
    if base and pin:
        gain = 1.0 - pin["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
        ok = gain >= 0.05 and pin["bottoming_rate"] == 0.0
        out.append(
            TargetResult(
                env,
                "nominal",
                "metering_pin",
                "nominal: metering pin >= 5 % below the best fixed orifice, no bottoming",
                ok,
                f"{pin['mean_peak_ground_force_W']:.3f} W vs {base['mean_peak_ground_force_W']:.3f} W "
                f"({100 * gain:.1f} % lower; passive {base['mean_ideal_ratio']:.3f}x ideal), "
                f"bottomed {pin['bottoming_rate']:.0%}",
            )
        )
    for suite, need in (("nominal", 0.10), ("monte_carlo", 0.15)):
        base = _row(rows, env, suite, "passive")
        semi = [r for r in (_row(rows, env, suite, n) for n in SEMI_ACTIVE) if r is not None]
        if not (base and semi):
            continue
        best = min(semi, key=lambda r: r["mean_peak_ground_force_W"])
        gain = 1.0 - best["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
        if suite == "nominal":
            ok = gain >= need and best["bottoming_rate"] == 0.0
            rule = "no bottoming"
        else:
            ok = gain >= need and best["bottoming_rate"] <= base["bottoming_rate"]
            rule = "no more bottoming"
        out.append(
            TargetResult(
                env,
                suite,
                best["controller"],
                f"{suite}: best semi-active >= {need:.0%} below the best fixed orifice, {rule}",
                ok,
                f"{best['controller']} {best['mean_peak_ground_force_W']:.3f} W vs passive "
                f"{base['mean_peak_ground_force_W']:.3f} W ({100 * gain:.1f} % lower), bottoming "
                f"{best['bottoming_rate']:.1%} vs {base['bottoming_rate']:.1%}",
            )
        )
    return out


#: The in-service contest's suite, and the IQM normalized score points the best agent must lead by.
CONTEST_SUITE = "in_service_monte_carlo"
CONTEST_MARGIN = 10.0
#: The fewest training seeds an agent's contest row may rest on: a learned result is a claim about a distribution.
CONTEST_MIN_SEEDS = 5
#: The classical designs made for the in-service drop, and the laws designed for the laboratory drop (v0).
ROBUST = ("force_tracking_kalman", "lqr_kalman", "force_tracking_adaptive")
V0_DESIGNED = ("force_tracking", "lqr", "skyhook", "metering_pin", "passive")


def _best_scored(rows, names):
    """The row of highest ``iqm_normalized_score`` among ``rows`` whose controller is in ``names`` (None if none)."""
    scored = [r for r in rows if r["controller"] in names and r.get("iqm_normalized_score") is not None]
    return max(scored, key=lambda r: r["iqm_normalized_score"], default=None)


def _score(row) -> str:
    interval = ""
    if row.get("iqm_ci_low") is not None:
        interval = f" [{row['iqm_ci_low']:.1f}, {row['iqm_ci_high']:.1f}] over {row['num_seeds']} seeds"
    return f"{row['controller']} {row['iqm_normalized_score']:.1f}{interval}"


def contest_targets(rows: list[dict]) -> list[TargetResult]:
    """The in-service contest on :data:`CONTEST_SUITE`, by IQM normalized score (0 the passive strut, 100
    the per-drop optimum; :func:`baselines.benchmark.drop_test.add_scores`):

    * the best agent (``agent:`` rows) at least :data:`CONTEST_MARGIN` points above the best classical
      controller, with its 95 % bootstrap interval over its training seeds (at least :data:`CONTEST_MIN_SEEDS`)
      wholly above that controller's IQM;
    * the best robust classical design (:data:`ROBUST`) above the best law designed on the laboratory drop
      (:data:`V0_DESIGNED`).

    Both are reported once the suite has rows; where a side has no scored row the target is not met, and its
    detail says what is missing.
    """
    env, suite = "DropTest", CONTEST_SUITE
    mine = [r for r in rows if r.get("env", env) == env and r["suite"] == suite]
    if not mine:
        return []
    agents = {r["controller"] for r in mine if r["controller"].startswith("agent:")}
    classical = {r["controller"] for r in mine} - agents
    agent, best = _best_scored(mine, agents), _best_scored(mine, classical)
    rule = f"{suite}: best agent >= {CONTEST_MARGIN:g} points of IQM normalized score above the best classical "
    rule += "controller, its bootstrap interval excluding that controller's"
    if agent is None or best is None:
        missing = "an agent" if agent is None else "a classical controller"
        out = [TargetResult(env, suite, "agent", rule, False, f"not evaluated: no scored row of {missing}")]
    else:
        lead = agent["iqm_normalized_score"] - best["iqm_normalized_score"]
        low = agent.get("iqm_ci_low")
        excludes = low is not None and low > best["iqm_normalized_score"]
        seeds = agent.get("num_seeds", 1)
        detail = f"{_score(agent)} vs {_score(best)} ({lead:+.1f} points)"
        if low is None:
            detail += ", no interval (one seed)"
        elif seeds < CONTEST_MIN_SEEDS:
            detail += f", {seeds} seeds (at least {CONTEST_MIN_SEEDS} needed)"
        holds = lead >= CONTEST_MARGIN and excludes and seeds >= CONTEST_MIN_SEEDS
        out = [TargetResult(env, suite, agent["controller"], rule, holds, detail)]
    robust, v0 = _best_scored(mine, ROBUST), _best_scored(mine, V0_DESIGNED)
    rule = f"{suite}: best robust classical design above the best law designed on the laboratory drop"
    if robust is None or v0 is None:
        missing = "a robust design" if robust is None else "a v0-designed law"
        out.append(TargetResult(env, suite, "robust", rule, False, f"not evaluated: no scored row of {missing}"))
    else:
        lead = robust["iqm_normalized_score"] - v0["iqm_normalized_score"]
        detail = f"{_score(robust)} vs {_score(v0)} ({lead:+.1f} points)"
        out.append(TargetResult(env, suite, robust["controller"], rule, lead > 0.0, detail))
    return out


# Retraction ------------------------------------------------------------------------------------------------


def retraction_targets(rows: list[dict]) -> list[TargetResult]:
    """Nominal: the LQR tracks the force path with a lower RMS error than the PID; both stow within the
    nominal time (7 s) with the load pressure within the supply."""
    env = "Retraction"
    pid, lqr = (_row(rows, env, "nominal", n) for n in ("pid", "lqr"))
    if not (pid and lqr):
        return []
    nominal = presets.F15_RETRACTION.nominal_time
    out = [
        TargetResult(
            env,
            "nominal",
            "lqr",
            "nominal: LQR force RMS error below the PID's",
            lqr["force_rms_error"] < pid["force_rms_error"],
            f"lqr {lqr['force_rms_error']:.1f} N vs pid {pid['force_rms_error']:.1f} N",
        )
    ]
    for row in (pid, lqr):
        ok = row["uplock_rate"] == 1.0 and row["max_retraction_time"] <= nominal and row["peak_pressure_ratio"] <= 1.0
        out.append(
            TargetResult(
                env,
                "nominal",
                row["controller"],
                f"nominal: {row['controller']} stows within {nominal:g} s, pressure within the supply",
                ok,
                f"up-lock {row['uplock_rate']:.0%} at {row['mean_retraction_time']:.3f} s, peak pressure "
                f"{row['peak_pressure_ratio']:.3f} P_s",
            )
        )
    return out


# Actuator --------------------------------------------------------------------------------------------------


def actuator_targets(rows: list[dict]) -> list[TargetResult]:
    """The simple-model designs degrade on the compressible plant (RMS error at least 1.5 times the own design's)."""
    env = "Actuator"
    out = []
    for suite in ("paper", "step"):
        for law in ("pid", "lqr"):
            own, simple = (_row(rows, env, suite, n) for n in (law, law + "_simple_design"))
            if own and simple:
                ratio = simple["rms_error"] / max(own["rms_error"], 1e-12)
                out.append(
                    TargetResult(
                        env,
                        suite,
                        law + "_simple_design",
                        f"{suite}: {law} designed on the simple model degrades on the compressible plant",
                        ratio >= 1.5,
                        f"{simple['rms_error'] * 1e3:.2f} mm vs {own['rms_error'] * 1e3:.2f} mm ({ratio:.1f}x)",
                    )
                )
    return out


# Agents ----------------------------------------------------------------------------------------------------

#: The agents' DropTest targets (the RL issue's): fractions below the best fixed orifice (``passive``).
DROP_NOMINAL_GAIN = 0.15
DROP_MONTE_CARLO_GAIN = 0.20
#: The classical controllers :func:`agent_targets` compares an agent with, per environment.
TARGET_BASELINES = {"DropTest": ("passive", *SEMI_ACTIVE), "Retraction": ("pid",)}


def _key(row, part):
    """The first column of ``row`` whose name contains ``part`` (suites of other environments name theirs)."""
    return next((k for k in row if part in k and isinstance(row[k], (int, float))), None)


def agent_targets(env: str, rows: list[dict], agent_names: Iterable[str]) -> list[TargetResult]:
    """The RL issue's targets for each agent: DropTest against the best fixed orifice and the semi-active laws,
    Retraction against PID on every suite.  ``rows`` are the benchmark's (those of other environments are
    ignored; rows without an ``"env"`` key count as ``env``'s); none where the rows are missing.  The targets
    are the laboratory plant's, where the shipped agents were trained: rows of suites that ran a later version
    (``"env_id"`` other than the ``-v0``'s) do not count."""
    v0 = spec(env).id
    rows = [r if "env" in r else dict(r, env=env) for r in rows if r.get("env_id", v0) == v0]
    out = []
    for name in agent_names:
        if env == "DropTest":
            base, agent = _row(rows, env, "nominal", "passive"), _row(rows, env, "nominal", name)
            if base and agent:
                gain = 1 - agent["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
                ok = gain >= DROP_NOMINAL_GAIN and agent["bottoming_rate"] == 0.0
                out.append(
                    TargetResult(
                        env,
                        "nominal",
                        name,
                        f"{name}: nominal >= {DROP_NOMINAL_GAIN:.0%} below the best fixed orifice, no bottoming",
                        ok,
                        f"{agent['mean_peak_ground_force_W']:.3f} W vs {base['mean_peak_ground_force_W']:.3f} W "
                        f"({100 * gain:.1f} % lower), bottomed {agent['bottoming_rate']:.0%}",
                    )
                )
            base, agent = _row(rows, env, "monte_carlo", "passive"), _row(rows, env, "monte_carlo", name)
            if base and agent:
                gain = 1 - agent["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
                semi = [r for r in (_row(rows, env, "monte_carlo", n) for n in SEMI_ACTIVE) if r is not None]
                best = min(semi, key=lambda r: r["mean_peak_ground_force_W"]) if semi else None
                beats = best is None or agent["mean_peak_ground_force_W"] < best["mean_peak_ground_force_W"]
                ok = gain >= DROP_MONTE_CARLO_GAIN and agent["bottoming_rate"] <= base["bottoming_rate"] and beats
                versus = (
                    f", best semi-active {best['controller']} {best['mean_peak_ground_force_W']:.3f} W" if best else ""
                )
                out.append(
                    TargetResult(
                        env,
                        "monte_carlo",
                        name,
                        f"{name}: Monte-Carlo mean >= {DROP_MONTE_CARLO_GAIN:.0%} below the best fixed orifice, "
                        "no more bottoming, below the best semi-active controller",
                        ok,
                        f"{agent['mean_peak_ground_force_W']:.3f} W vs passive "
                        f"{base['mean_peak_ground_force_W']:.3f} W "
                        f"({100 * gain:.1f} % lower){versus}, bottoming {agent['bottoming_rate']:.1%} vs "
                        f"{base['bottoming_rate']:.1%}",
                    )
                )
        elif env == "Retraction":
            for suite in dict.fromkeys(r["suite"] for r in rows if r["env"] == env):
                pid, agent = _row(rows, env, suite, "pid"), _row(rows, env, suite, name)
                if not (pid and agent):
                    continue
                rms, peak = _key(pid, "force_rms_error"), _key(pid, "peak_actuator_force")
                if rms is None or peak is None or rms not in agent or peak not in agent:
                    continue
                ok = agent[rms] < pid[rms] and agent[peak] <= pid[peak]
                out.append(
                    TargetResult(
                        env,
                        suite,
                        name,
                        f"{name} ({suite}): lower force-path RMS error than PID, peak force no higher",
                        ok,
                        f"{rms} {agent[rms]:.4g} vs {pid[rms]:.4g}, {peak} {agent[peak]:.4g} vs {pid[peak]:.4g}",
                    )
                )
    return out
