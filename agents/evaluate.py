"""Rank trained agents next to the baselines on the benchmark's suites: ``python -m agents.evaluate``.

Each ``--agent`` (a run or policy directory, a model ``.zip``, a shipped policy name such as
``DropTest_ppo``; ``LABEL=PATH`` names it) is registered as the controller ``agent:<label>``
(:func:`agents.register_agents`) and the benchmark's own :func:`baselines.benchmark.run` runs it
with the classical controllers on that environment's suites: the same scenarios, the same table
and files (``results.md``, ``.csv``, ``.json``, plots), the benchmark's targets, plus the agents'
targets (:func:`agent_targets`).  Without ``--agent`` the shipped policies are used.

Options: ``--env NAME`` (repeatable filter), ``--quick`` (the benchmark's small Monte-Carlo suite),
``--out DIR`` (default ``results/agents``; one sub-directory per environment when there are
several), ``--baselines a,b`` (default: every registered classical controller; ``none`` for
agents only), ``--no-plots``.
"""

import argparse
import json
from pathlib import Path

import agents

#: The agents' DropTest targets (the issue's): fractions below the best fixed orifice (``passive``).
DROP_NOMINAL_GAIN = 0.15
DROP_MONTE_CARLO_GAIN = 0.20
#: The semi-active controllers an agent must beat on the Monte-Carlo mean.
SEMI_ACTIVE = ("force_tracking", "skyhook", "lqr")
#: The classical controllers :func:`agent_targets` compares an agent with, per environment.
TARGET_BASELINES = {"DropTest": ("passive", *SEMI_ACTIVE), "Retraction": ("pid",)}


def _row(rows, suite, controller):
    return next((r for r in rows if r["suite"] == suite and r["controller"] == controller), None)


def _key(row, part):
    """The first column of ``row`` whose name contains ``part`` (suites of other environments name theirs)."""
    return next((k for k in row if part in k and isinstance(row[k], (int, float))), None)


def agent_targets(env: str, rows: list[dict], agent_names) -> list[tuple[str, bool, str]]:
    """The issue's targets for each agent: DropTest against the best fixed orifice and the semi-active laws,
    Retraction against PID.  Returns ``(target, holds, detail)`` triples (none where the rows are missing)."""
    out = []
    for name in agent_names:
        if env == "DropTest":
            base, agent = _row(rows, "nominal", "passive"), _row(rows, "nominal", name)
            if base and agent:
                gain = 1 - agent["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
                ok = gain >= DROP_NOMINAL_GAIN and agent["bottoming_rate"] == 0.0
                out.append(
                    (
                        f"{name}: nominal >= {DROP_NOMINAL_GAIN:.0%} below the best fixed orifice, no bottoming",
                        ok,
                        f"{agent['mean_peak_ground_force_W']:.3f} W vs {base['mean_peak_ground_force_W']:.3f} W "
                        f"({100 * gain:.1f} % lower), bottomed {agent['bottoming_rate']:.0%}",
                    )
                )
            base, agent = _row(rows, "monte_carlo", "passive"), _row(rows, "monte_carlo", name)
            if base and agent:
                gain = 1 - agent["mean_peak_ground_force_W"] / base["mean_peak_ground_force_W"]
                semi = [r for r in (_row(rows, "monte_carlo", n) for n in SEMI_ACTIVE) if r is not None]
                best = min(semi, key=lambda r: r["mean_peak_ground_force_W"]) if semi else None
                beats = best is None or agent["mean_peak_ground_force_W"] < best["mean_peak_ground_force_W"]
                ok = gain >= DROP_MONTE_CARLO_GAIN and agent["bottoming_rate"] <= base["bottoming_rate"] and beats
                versus = (
                    f", best semi-active {best['controller']} {best['mean_peak_ground_force_W']:.3f} W" if best else ""
                )
                out.append(
                    (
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
            for suite in dict.fromkeys(r["suite"] for r in rows):
                pid, agent = _row(rows, suite, "pid"), _row(rows, suite, name)
                if not (pid and agent):
                    continue
                rms, peak = _key(pid, "force_rms_error"), _key(pid, "peak_actuator_force")
                if rms is None or peak is None or rms not in agent or peak not in agent:
                    continue
                ok = agent[rms] < pid[rms] and agent[peak] <= pid[peak]
                out.append(
                    (
                        f"{name} ({suite}): lower force-path RMS error than PID, peak force no higher",
                        ok,
                        f"{rms} {agent[rms]:.4g} vs {pid[rms]:.4g}, {peak} {agent[peak]:.4g} vs {pid[peak]:.4g}",
                    )
                )
    return out


def evaluate(
    agent_sources=None, envs=None, quick=False, out="results/agents", baselines=None, plots=True, progress=True
):
    """Run the benchmark for the agents (and the baselines) of each environment; returns ``{env: report}``.

    ``report`` is :func:`baselines.benchmark.run`'s, with ``"agent_targets"`` added; ``agent_sources``
    as :func:`agents.register_agents` takes them (``None``: the shipped policies).
    """
    from baselines import benchmark
    from baselines.controller import AGENT_PREFIX, CONTROLLERS

    sources = list(agent_sources) if agent_sources is not None else None
    if sources is not None and not sources:
        raise ValueError("no agents given")
    policies = []
    for item in sources if sources is not None else [(p.name.rsplit("_", 1)[1], p) for p in agents.shipped_policies()]:
        label, source = item if isinstance(item, tuple) else (None, item)
        policies.append((label, agents.load(source)))
    if not policies:
        raise ValueError("no agents: pass --agent PATH (nothing is shipped in agents/policies/ yet)")
    by_env: dict[str, list[str]] = {}
    for label, policy in policies:
        (name,) = agents.register_agents([(label, policy)] if label else [policy])
        by_env.setdefault(policy.env_name, []).append(name)
    wanted = [agents.env_name(e) for e in envs] if envs else list(by_env)
    missing = [e for e in wanted if e not in benchmark.ENVS]
    if missing:
        raise KeyError(f"the benchmark has no suites for {', '.join(missing)} yet (has: {', '.join(benchmark.ENVS)})")
    out = Path(out)
    reports = {}
    for env in wanted:
        names = by_env.get(env, [])
        if not names:
            continue
        classical = list(CONTROLLERS.get(env, {})) if baselines is None else [b for b in baselines if b]
        target = out / env if len(wanted) > 1 else out
        report = benchmark.run([env], classical + names, quick=quick, out=target, plots=plots, progress=progress)
        # benchmark.run checks the agents' targets too (agent_targets); they are the ones naming an agent.
        report["agent_targets"] = [t[1:] for t in report["targets"] if t[1].startswith(AGENT_PREFIX)]
        (target / "agent_targets.json").write_text(
            json.dumps([{"target": t, "holds": ok, "detail": d} for t, ok, d in report["agent_targets"]], indent=2)
            + "\n"
        )
        report["files"].append(target / "agent_targets.json")
        reports[env] = report
    return reports


def _source(text: str):
    label, sep, path = text.partition("=")
    return (label, path) if sep and label and not Path(text).exists() else text


def main(argv=None) -> int:
    from baselines import benchmark

    parser = argparse.ArgumentParser(prog="gear-env-evaluate", description=__doc__.splitlines()[0])
    parser.add_argument("--agent", action="append", metavar="[LABEL=]PATH", help="a trained agent (repeatable)")
    parser.add_argument("--env", action="append", help="only this environment (repeatable; name or id)")
    parser.add_argument("--quick", action="store_true", help="the benchmark's small Monte-Carlo suite")
    parser.add_argument("--out", default="results/agents", help="output directory (default results/agents)")
    parser.add_argument("--baselines", help="comma-separated classical controllers (default all; 'none')")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads (default 1)")
    args = parser.parse_args(argv)
    if args.torch_threads:
        import torch

        torch.set_num_threads(args.torch_threads)
    baselines = None
    if args.baselines is not None:
        baselines = [] if args.baselines.strip() == "none" else [b.strip() for b in args.baselines.split(",")]
    sources = [_source(a) for a in args.agent] if args.agent else None
    reports = evaluate(sources, args.env, args.quick, args.out, baselines, not args.no_plots, not args.no_progress)
    for env, report in reports.items():
        print(f"\n{env}")
        print(benchmark._format(report["rows"], markdown=False))
        if report["targets"]:
            print("\nTargets")
            for _, what, ok, detail in report["targets"]:
                print(f"  [{'PASS' if ok else 'FAIL'}] {what}\n         {detail}")
        print(f"\nwrote {', '.join(str(f) for f in report['files'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
