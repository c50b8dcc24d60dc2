"""Rank trained agents next to the baselines on the benchmark's suites: ``python -m agents.evaluate``.

Each ``--agent`` (a run or policy directory, a model ``.zip``, a shipped policy name such as
``DropTest_ppo``; ``LABEL=PATH`` names it) is registered as the controller ``agent:<label>``
(:func:`agents.register_agents`) and the benchmark's own :func:`baselines.benchmark.run` runs it
with the classical controllers on that environment's suites: the same scenarios, the same table
and files (``results.md``, ``.csv``, ``.json``, plots), the benchmark's targets, plus the agents'
targets (:func:`baselines.targets.agent_targets`, re-exported here).  Without ``--agent`` the shipped policies are used.

Options: ``--env NAME`` (repeatable filter), ``--quick`` (the benchmark's small Monte-Carlo suite),
``--out DIR`` (default ``results/agents``; one sub-directory per environment when there are
several), ``--baselines a,b`` (default: every registered classical controller; ``none`` for
agents only), ``--no-plots``.

Over seeds (:func:`evaluate_seeds`): ``--runs DIR [DIR ...]`` (run directories, one per seed, as
``agents.train`` writes them) and/or ``--sweep DIR`` (``agents.train --seeds``' ``DIR/seed<k>/`` or a sweep's
``DIR/<combination>/seed<k>/``; ``--combination NAME`` picks one of several) evaluate each seed's policy
(``best/``, or the final model with ``--model final``) on the benchmark suites of ``--suites a,b`` (default: the
suites the seeds were validated on), the Monte-Carlo ones at their ``--quick`` size with ``--quick``.  Per
suite: each seed's per-drop figure (DropTest: peak ground force / W), the per-drop normalized score against the
``passive`` controller's peaks on the same drops (:func:`baselines.optimum.normalized_scores`: 0 passive, 100 the
optimum), and over (seeds x drops) the interquartile mean with its 95 % stratified bootstrap interval
(:func:`baselines.stats.iqm_interval`, Agarwal et al., NeurIPS 2021), the mean and each seed's mean.  Writes
``evaluation.json``, ``evaluation.md`` and ``evaluation.png`` (the score distributions per seed and pooled, and
the performance profile) to ``--out`` (default: the ``--sweep`` directory, else the first run's parent), and
names the shipped seed by the rule fixed before training (:func:`shipping_seed`, ``--rule``): by default the
seed whose final validation return on the last validation suite is the median of the seeds'.
"""

import argparse
import json
import re
from pathlib import Path

import numpy as np

import agents
from baselines.targets import (
    DROP_MONTE_CARLO_GAIN,
    DROP_NOMINAL_GAIN,
    SEMI_ACTIVE,
    TARGET_BASELINES,
    TargetResult,
    agent_targets,
    format_target,
)

# The agents' targets live with the benchmark's (baselines.targets); re-exported here, where they were.
__all__ = [
    "DROP_MONTE_CARLO_GAIN",
    "DROP_NOMINAL_GAIN",
    "SEMI_ACTIVE",
    "TARGET_BASELINES",
    "TargetResult",
    "agent_targets",
    "evaluate",
    "evaluate_seeds",
    "main",
    "seed_runs",
    "shipping_seed",
]


def evaluate(
    agent_sources=None, envs=None, quick=False, out="results/agents", baselines=None, plots=True, progress=True
):
    """Run the benchmark for the agents (and the baselines) of each environment; returns ``{env: report}``.

    ``report`` is :func:`baselines.benchmark.run`'s, with ``"agent_targets"`` added (the
    :class:`~baselines.targets.TargetResult` records of the agents); ``agent_sources``
    as :func:`agents.register_agents` takes them (``None``: the shipped policies).
    """
    from baselines import benchmark
    from baselines.controller import AGENT_PREFIX, CONTROLLERS

    sources = list(agent_sources) if agent_sources is not None else None
    if sources is not None and not sources:
        raise ValueError("no agents given")
    policies = []
    for item in sources if sources is not None else agents.shipped_agents():
        label, source = item if isinstance(item, tuple) else (None, item)
        policies.append((label, agents.load(source)))  # registered with its directory's seeds (policy.folder)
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
        # benchmark.run checks the agents' targets too (agent_targets); they are the ones about an agent.
        report["agent_targets"] = [t for t in report["targets"] if t.controller.startswith(AGENT_PREFIX)]
        (target / "agent_targets.json").write_text(
            json.dumps([t.as_dict() for t in report["agent_targets"]], indent=2) + "\n"
        )
        report["files"].append(target / "agent_targets.json")
        reports[env] = report
    return reports


# Over seeds -----------------------------------------------------------------------------------------------

#: The per-episode figure whose distribution the statistics are of, per environment (lower is better).
EPISODE_FIGURE = {"DropTest": "peak_ground_force_W", "Retraction": "force_rms_error"}
#: The controller the normalized score calls 0 (its per-drop peaks are ``zero_peaks_W``).
ZERO_CONTROLLER = "passive"
#: The shipping rule fixed before training (:func:`shipping_seed`).
DEFAULT_RULE = "median_final_return"
#: Rules :func:`shipping_seed` knows: ``median_final_return[:SUITE]`` (default suite: the last validation suite),
#: ``median_final_score`` (the mean validation return over the suites), ``seed:K`` (a seed named in advance).
RULES = ("median_final_return", "median_final_return:SUITE", "median_final_score", "seed:K")
CONFIDENCE = 0.95
_SEED_DIR = re.compile(r"seed(\d+)$")


def seed_runs(directory, combination: str | None = None) -> dict[int, Path]:
    """``{seed: run directory}`` of a multi-seed directory: ``agents.train --seeds``' (``seeds.json``,
    ``DIR/seed<k>/``) or a sweep's (``DIR/<combination>/seed<k>/``; ``combination`` picks one of several).

    Raises:
        FileNotFoundError: no ``seed<k>/train.json`` under ``directory``.
        ValueError: several combinations and ``combination`` not given (or not one of them).
    """
    from agents.train import SEEDS_FILE

    directory = Path(directory)
    listing = directory / SEEDS_FILE
    if listing.exists() and combination is None:
        runs = json.loads(listing.read_text())["runs"]
        return {int(seed): directory / path for seed, path in runs.items()}
    found: dict[str, dict[int, Path]] = {}
    for record in sorted(directory.glob("*/train.json")) + sorted(directory.glob("*/*/train.json")):
        match = _SEED_DIR.match(record.parent.name)
        if match:
            parent = record.parent.parent
            name = "" if parent == directory else parent.name
            found.setdefault(name, {})[int(match.group(1))] = record.parent
    if not found:
        raise FileNotFoundError(f"no seed<k>/train.json under {directory}")
    if combination is None and len(found) > 1:
        raise ValueError(f"{directory} holds several combinations, pick one: {', '.join(sorted(found))}")
    name = next(iter(found)) if combination is None else combination
    if name not in found:
        raise ValueError(f"combination {combination!r} not in {directory} (has: {', '.join(sorted(found))})")
    return dict(sorted(found[name].items()))


def _run_seed(run: Path) -> int:
    return int(json.loads((run / "train.json").read_text())["seed"])


def shipping_seed(records: dict[int, dict], rule: str | None = None) -> dict:
    """The seed the shipping rule picks from the seeds' ``train.json`` records (``{seed: record}``: a run's, or a
    shipped seed's, whose ``run_validation`` is its run's validation record).

    ``rule`` (default :data:`DEFAULT_RULE`): ``median_final_return`` -- the seed whose final validation return on
    the last validation suite (``median_final_return:SUITE``: on that suite) is the median of the seeds'; with an
    even number of seeds, the lower of the two middle values; ``median_final_score`` -- the same on the mean
    validation return over the suites (``final["score"]``); ``seed:K`` -- seed ``K``.  Ties go to the lower seed.

    Returns:
        ``{"rule", "seed", "values": {seed: the value ranked}, "description"}``.

    Raises:
        ValueError: an unknown rule, a seed the records lack, or a record without the value ranked.
    """
    rule = rule or DEFAULT_RULE
    kind, _, argument = rule.partition(":")
    if kind == "seed":
        try:
            seed = int(argument)
        except ValueError:
            raise ValueError(f"rule {rule!r}: seed:K takes an integer") from None
        if seed not in records:
            raise ValueError(f"rule {rule!r}: no seed {seed} among {sorted(records)}")
        return {"rule": rule, "seed": seed, "values": {}, "description": f"seed {seed}, named before training"}
    if kind not in ("median_final_return", "median_final_score") or (kind == "median_final_score" and argument):
        raise ValueError(f"unknown rule {rule!r}; known: {', '.join(RULES)}")
    values, what = {}, None
    for seed, record in sorted(records.items()):
        final = (record.get("run_validation") or record["validation"])["final"]  # a shipped seed's, or a run's
        if kind == "median_final_score":
            values[seed], what = float(final["score"]), "final validation return (mean over the suites)"
            continue
        suite = argument or list(final["suites"])[-1]
        if suite not in final["suites"]:
            have = ", ".join(final["suites"])
            raise ValueError(f"rule {rule!r}: seed {seed} was not validated on {suite!r} (has {have})")
        values[seed], what = float(final["suites"][suite]["mean_return"]), f"final {suite} validation return"
    ranked = sorted(values.values())
    median = ranked[(len(ranked) - 1) // 2]  # the lower median of an even count
    seed = min(s for s, value in values.items() if value == median)  # of the seeds at the median, the lowest
    description = f"the seed whose {what} is the median of the {len(values)} seeds'"
    return {"rule": rule, "seed": seed, "values": values, "description": description}


def _episode_figures(env: str, controller, bench, suite, quick: bool) -> np.ndarray:
    from baselines.controller import rollout

    vec = bench.make_env(suite, suite.size(quick))
    try:
        metrics, _ = rollout(vec, controller, seed=suite.seed)
    finally:
        vec.close()
    return np.array([m[EPISODE_FIGURE[env]] for m in metrics], dtype=float)


def _statistics(scores: np.ndarray, prefix: str) -> dict:
    """IQM with its stratified bootstrap interval (drops the strata, seeds resampled), mean, each seed's mean."""
    from baselines.stats import iqm_interval

    value, low, high = iqm_interval(scores, confidence=CONFIDENCE)
    return {
        f"iqm_{prefix}": float(value),
        f"iqm_{prefix}_ci_low": float(low),
        f"iqm_{prefix}_ci_high": float(high),
        f"mean_{prefix}": float(np.mean(scores)),
        f"seed_mean_{prefix}": [float(v) for v in np.mean(scores, axis=1)],
    }


def evaluate_seeds(
    runs, suites=None, quick=False, out=None, rule=None, model="best", plots=True, progress=True
) -> dict:
    """Evaluate one configuration's seeds on the benchmark suites and its statistics over them.

    Args:
        runs: run directories, one per seed (a list, or ``{seed: directory}`` as :func:`seed_runs` gives); the
            seed is the one in each ``train.json``.
        suites: names of the environment's benchmark suites (default: the suites the seeds were validated on).
        quick: the Monte-Carlo suites at their ``--quick`` size.
        out: where ``evaluation.json``, ``.md`` and ``.png`` go (``None``: nowhere).
        rule: the shipping rule (:func:`shipping_seed`).
        model: ``"best"`` (each run's ``best/``, where it has one) or ``"final"`` (the run's final model).

    Returns:
        ``evaluation.json``'s content: ``seeds``, ``runs``, ``shipping`` (:func:`shipping_seed`) and ``suites``,
        one entry per suite with each seed's per-drop figure, ``zero_peaks_W`` (passive's), the per-drop
        ``normalized_scores`` where the suite has optima (:func:`baselines.optimum.optima`) and the statistics over
        (seeds x drops): ``num_seeds``, ``iqm_normalized_score``, ``iqm_ci_low``, ``iqm_ci_high``,
        ``mean_normalized_score``, ``seed_mean_normalized_scores`` (the benchmark's row keys), and the same of the
        figure (``iqm_<figure>``, ``iqm_<figure>_ci_low``, ``mean_<figure>``, ``seed_mean_<figure>``...).
    """
    from tqdm.auto import tqdm

    from baselines import benchmark
    from baselines.controller import AGENT_PREFIX, make_controller
    from baselines.optimum import normalized_scores, optima

    if model not in ("best", "final"):
        raise ValueError(f"model must be 'best' or 'final', got {model!r}")
    paths = [Path(r) for r in (runs.values() if isinstance(runs, dict) else runs)]
    paths = [p.parent if p.name == "best" else p for p in paths]
    if len(paths) < 2:
        raise ValueError(f"statistics over seeds need at least 2 runs, got {len(paths)}")
    records = {}
    for path in paths:
        record = json.loads((path / "train.json").read_text())
        if int(record["seed"]) in records:
            raise ValueError(f"two runs of seed {record['seed']}: {records[int(record['seed'])]['run_dir']}, {path}")
        records[int(record["seed"])] = dict(record, run_dir=str(path))
    seeds = sorted(records)
    sources = {s: Path(records[s]["run_dir"]) for s in seeds}
    if model == "best":
        sources = {s: (p / "best" if (p / "best").is_dir() else p) for s, p in sources.items()}
    policies = {s: agents.load(sources[s]) for s in seeds}
    envs = {p.env_name for p in policies.values()}
    if len(envs) != 1:
        raise ValueError(f"the runs are of several environments: {sorted(envs)}")
    (env,) = envs
    if env not in benchmark.ENVS or env not in EPISODE_FIGURE:
        raise KeyError(f"no benchmark suites and per-episode figure for {env!r}")
    bench = benchmark.ENVS[env]
    if suites is None:
        first = records[seeds[0]].get("validation_set") or []
        suites = [v["name"] for v in first if any(s.name == v["name"] for s in bench.suites)] or None
    chosen = [s for s in bench.suites if suites is None or s.name in suites]
    unknown = sorted(set(suites or ()) - {s.name for s in bench.suites})
    if unknown or not chosen:
        raise ValueError(f"no suites {unknown or suites} for {env} (has: {', '.join(s.name for s in bench.suites)})")
    figure = EPISODE_FIGURE[env]
    shipping = shipping_seed(records, rule)
    results = []
    bar = tqdm(total=len(chosen) * (len(seeds) + 1), desc="evaluate", unit="run", disable=not progress)
    for suite in chosen:
        calibration = bench.calibration(suite)
        entry = {"suite": suite.name, "env_id": suite.env_spec(env).id, "num_seeds": len(seeds)}
        figures = {}
        for seed in seeds:
            controller = policies[seed].controller(suite.design, name=f"{AGENT_PREFIX}seed{seed}", **calibration)
            figures[seed] = _episode_figures(env, controller, bench, suite, quick)
            bar.update()
        matrix = np.stack([figures[s] for s in seeds])
        entry["num_drops"] = int(matrix.shape[1])
        entry[figure] = {str(s): figures[s].tolist() for s in seeds}
        entry.update(_statistics(matrix, figure))
        best_known = optima(suite.name) if env == "DropTest" else None
        if best_known is not None:
            zero = make_controller(env, ZERO_CONTROLLER, suite.design, **calibration)
            zero_peaks = _episode_figures(env, zero, bench, suite, quick)
            scores = np.stack([normalized_scores(suite.name, figures[s], zero_peaks) for s in seeds])
            entry["zero_peaks_W"] = zero_peaks.tolist()
            entry["normalized_scores"] = {str(s): scores[i].tolist() for i, s in enumerate(seeds)}
            entry["num_scored_drops"] = int(scores.shape[1])
            stats = _statistics(scores, "normalized_score")
            # the benchmark's agent-row keys (results.json)
            entry["iqm_normalized_score"] = stats.pop("iqm_normalized_score")
            entry["iqm_ci_low"] = stats.pop("iqm_normalized_score_ci_low")
            entry["iqm_ci_high"] = stats.pop("iqm_normalized_score_ci_high")
            entry["seed_mean_normalized_scores"] = stats.pop("seed_mean_normalized_score")
            entry.update(stats)
        bar.update()
        results.append(entry)
    bar.close()
    report = {
        "env": env,
        "env_id": records[seeds[0]]["env_id"],
        "algo": records[seeds[0]]["algo"],
        "figure": figure,
        "confidence": CONFIDENCE,
        "quick": bool(quick),
        "model": model,
        "seeds": seeds,
        "runs": {str(s): records[s]["run_dir"] for s in seeds},
        "shipping": shipping,
        "suites": results,
    }
    if out is not None:
        report["files"] = [str(f) for f in write_evaluation(report, out, plots=plots)]
    return report


def interval_text(entry: dict, key: str, low: str, high: str, spec: str = ".4g") -> str:
    """``"value [low, high]"`` of ``entry``'s three keys, each formatted with ``spec``."""
    return f"{entry[key]:{spec}} [{entry[low]:{spec}}, {entry[high]:{spec}}]"


def write_evaluation(report: dict, out, plots=True) -> list[Path]:
    """``out/evaluation.json`` (``report``), ``out/evaluation.md`` and, with ``plots``, ``out/evaluation.png``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figure = report["figure"]
    (out / "evaluation.json").write_text(json.dumps(report, indent=2) + "\n")
    ship = report["shipping"]
    pct = f"{report['confidence']:.0%}"
    lines = [
        f"# {report['algo']} on {report['env_id']} over seeds {', '.join(map(str, report['seeds']))}",
        "",
        f"Each seed's {report['model']} model on the benchmark suites"
        + (" (--quick)" if report["quick"] else "")
        + f"; interquartile mean (IQM) over seeds x drops with its {pct} stratified bootstrap interval.",
        "",
        f"Shipped seed: **{ship['seed']}** by the rule `{ship['rule']}`: {ship['description']}"
        + (" (" + ", ".join(f"seed {s}: {v:.4g}" for s, v in ship["values"].items()) + ")." if ship["values"] else "."),
        "",
        f"| suite | seeds | drops | IQM normalized score [{pct} CI] | mean | per seed | IQM {figure} [{pct} CI] "
        f"| mean | per seed |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for entry in report["suites"]:
        drops = f"{entry['num_drops']}"
        if "iqm_normalized_score" in entry:
            drops += f" ({entry['num_scored_drops']} scored)" if entry["num_scored_drops"] != entry["num_drops"] else ""
            score = [
                interval_text(entry, "iqm_normalized_score", "iqm_ci_low", "iqm_ci_high"),
                f"{entry['mean_normalized_score']:.4g}",
                ", ".join(f"{v:.3g}" for v in entry["seed_mean_normalized_scores"]),
            ]
        else:
            score = ["— (no optima)", "—", "—"]
        peaks = [
            interval_text(entry, f"iqm_{figure}", f"iqm_{figure}_ci_low", f"iqm_{figure}_ci_high"),
            f"{entry[f'mean_{figure}']:.4g}",
            ", ".join(f"{v:.4g}" for v in entry[f"seed_mean_{figure}"]),
        ]
        lines.append("| " + " | ".join([entry["suite"], str(entry["num_seeds"]), drops, *score, *peaks]) + " |")
    lines += ["", "Normalized score (baselines.optimum): 0 is the passive strut's peak on a drop, 100 the optimum."]
    (out / "evaluation.md").write_text("\n".join(lines) + "\n")
    files = [out / "evaluation.json", out / "evaluation.md"]
    if plots:
        files.append(plot_evaluation(report, out / "evaluation.png"))
    return files


def plot_evaluation(report: dict, path) -> Path:
    """Per suite, box and strip plots of the per-drop scores (the figure where the suite has no optima) of each
    seed and pooled; and the performance profile (the fraction of seed x drop scores above each threshold, per
    scored suite pooled over the seeds)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure = report["figure"]
    suites = report["suites"]
    scored = [e for e in suites if "normalized_scores" in e]
    panels = len(suites) + bool(scored)  # the profile is of normalized scores: none without optima
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 4.0), squeeze=False)
    rng = np.random.default_rng(0)  # the strip's horizontal jitter only
    for ax, entry in zip(axes[0], suites, strict=False):
        has_score = "normalized_scores" in entry
        table = entry["normalized_scores"] if has_score else entry[figure]
        groups = [np.asarray(v) for v in table.values()] + [np.concatenate([np.asarray(v) for v in table.values()])]
        labels = [f"seed {s}" for s in table] + ["pooled"]
        ax.boxplot(groups, showfliers=False)
        ax.set_xticks(range(1, len(labels) + 1), labels, rotation=30)
        for i, values in enumerate(groups, start=1):
            ax.plot(i + rng.uniform(-0.15, 0.15, len(values)), values, ".", color="C0", alpha=0.4, markersize=3)
        if has_score:
            label = f"IQM {report['confidence']:.0%} CI"
            ax.axhspan(entry["iqm_ci_low"], entry["iqm_ci_high"], color="C3", alpha=0.15, label=label)
            ax.axhline(entry["iqm_normalized_score"], color="C3", label="IQM")
            ax.legend(fontsize=7)
        ax.set_title(entry["suite"], fontsize=9)
        ax.set_ylabel("normalized score" if has_score else figure)
    if scored:
        profile = axes[0][-1]
        for entry in scored:
            pooled = np.sort(np.concatenate([np.asarray(v) for v in entry["normalized_scores"].values()]))
            tau = np.linspace(pooled[0], pooled[-1], 200)
            profile.plot(tau, 1.0 - np.searchsorted(pooled, tau, side="right") / pooled.size, label=entry["suite"])
        profile.set_xlabel("normalized score τ")
        profile.set_ylabel("fraction of seed x drop scores > τ")
        profile.set_title("performance profile", fontsize=9)
        profile.legend(fontsize=7)
    fig.suptitle(f"{report['algo']} on {report['env_id']}: seeds {', '.join(map(str, report['seeds']))}", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def split_label(text: str) -> tuple[str | None, str]:
    """``(label, path)`` of a ``[LABEL=]PATH`` argument (``label`` ``None`` without one).

    Split at the first ``=``, unless ``text`` as a whole is an existing path: a sweep's combination directories
    have ``=`` in their names (``runs/sweep/learning_rate=1e-4``), so ``SAC=runs/sweep/learning_rate=1e-4`` is
    ``("SAC", "runs/sweep/learning_rate=1e-4")``.  :mod:`agents.summary` reads its arguments so too.
    """
    label, sep, path = text.partition("=")
    if sep and label and not Path(text).exists():
        return label, path
    return None, text


def _source(text: str):
    """An ``--agent`` argument as :func:`evaluate` takes it: ``(label, path)``, or the path alone."""
    label, path = split_label(text)
    return path if label is None else (label, path)


def main(argv=None) -> int:
    from baselines import benchmark

    parser = argparse.ArgumentParser(prog="gear-env-evaluate", description=__doc__.splitlines()[0])
    parser.add_argument("--agent", action="append", metavar="[LABEL=]PATH", help="a trained agent (repeatable)")
    parser.add_argument("--env", action="append", help="only this environment (repeatable; name or id)")
    parser.add_argument("--quick", action="store_true", help="the benchmark's small Monte-Carlo suite")
    parser.add_argument("--out", help="output directory (default results/agents; over seeds: the --sweep directory, "
                        "else the first run's parent)")  # fmt: skip
    parser.add_argument("--baselines", help="comma-separated classical controllers (default all; 'none')")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads (default 1)")
    seeds = parser.add_argument_group("over seeds (evaluation.json, .md, .png)")
    seeds.add_argument("--runs", nargs="+", metavar="DIR", help="run directories, one per seed")
    seeds.add_argument("--sweep", metavar="DIR", help="multi-seed runs: DIR/seed<k>/ or DIR/<combination>/seed<k>/")
    seeds.add_argument("--combination", help="the sweep's combination, when it has several")
    seeds.add_argument("--suites", help="comma-separated benchmark suites (default: those the seeds validated on)")
    seeds.add_argument("--rule", help=f"the shipping rule: {', '.join(RULES)} (default {DEFAULT_RULE})")
    seeds.add_argument("--model", default="best", choices=("best", "final"), help="each run's best/ (default) or final")
    args = parser.parse_args(argv)
    if args.torch_threads:
        import torch

        torch.set_num_threads(args.torch_threads)
    if args.runs or args.sweep:
        return _main_seeds(args)
    baselines = None
    if args.baselines is not None:
        baselines = [] if args.baselines.strip() == "none" else [b.strip() for b in args.baselines.split(",")]
    sources = [_source(a) for a in args.agent] if args.agent else None
    out = args.out or "results/agents"
    reports = evaluate(sources, args.env, args.quick, out, baselines, not args.no_plots, not args.no_progress)
    for env, report in reports.items():
        print(f"\n{env}")
        print(benchmark.format_table(report["rows"], markdown=False))
        if report["targets"]:
            print("\nTargets")
            for target in report["targets"]:
                print(format_target(target, env=False))
        print(f"\nwrote {', '.join(str(f) for f in report['files'])}")
    return 0


def _main_seeds(args: argparse.Namespace) -> int:
    runs = {}
    if args.sweep:
        runs.update(seed_runs(args.sweep, args.combination))
    for run in args.runs or ():
        path = Path(run).parent if Path(run).name == "best" else Path(run)
        runs[_run_seed(path)] = path
    out = args.out or args.sweep or Path(next(iter(runs.values()))).parent
    suites = args.suites.split(",") if args.suites else None
    plots, progress = not args.no_plots, not args.no_progress
    report = evaluate_seeds(runs, suites, args.quick, out, args.rule, args.model, plots, progress)
    print((Path(out) / "evaluation.md").read_text())
    print(f"wrote {', '.join(report['files'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
