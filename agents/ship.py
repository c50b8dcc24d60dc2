"""Ship a trained run to ``agents/policies/<Env>_<algo>/`` only if it meets its targets: ``python -m agents.ship``.

Runs the benchmark's full suites (:func:`baselines.benchmark.run`) with the classical controllers the
targets compare with and the run's policy, checks :func:`baselines.targets.agent_targets` (DropTest: all;
Retraction: the suites of ``--suites``, default ``nominal``), prints the table and, if every target
holds (or with ``--force``), writes the policy's acting part (``policy.pt``, :mod:`agents.export`: the actor
without the critics and optimizer state of ``model.zip``) and copies ``vecnormalize.pkl`` and ``train.json`` into
the policy directory, with the benchmark figures of every suite (``"benchmark"``) and the target results
(``"targets"``) added to ``train.json``; for a ``best/`` directory the run's wall time comes from the
run's own ``train.json``.  ``tests/test_agents_shipped.py`` re-checks shipped policies.

The policy directories are not versioned: ``agents/policies/<Env>_<algo>`` holds ``<Env>``'s ``-v0`` policy
(``agents.load(algo, env_id=...)`` and the plugin refuse another), so a later version's policy needs ``--dest``,
and a destination holding another env id's policy is refused (:func:`destination`).  Shipping over a policy of
the same id replaces its files, its training seeds included.

With ``--seeds DIR`` (the multi-seed directory the shipped run is one seed of: ``agents.train --seeds``' or a
sweep's), every seed's ``best/`` policy is shipped too, into ``<dest>/seeds/seed<k>/`` (:func:`ship_seeds`), and
the benchmark runs them all (the agent's ``seed_factories``).  Which seed is shipped as the policy is the rule
stated before training (``--rule``, default the median seed; ``python -m agents.evaluate --sweep DIR`` names
it), not the best seed: a source of another seed is refused before anything runs (:func:`check_shipping_rule`),
and ``--force`` ships it with ``"forced": true`` in its ``train.json``.

Example::

    python -m agents.ship runs/DropTest_ppo_s0/best
    python -m agents.ship runs/sweep_DropTest-v1_sac/default/seed2/best --seeds runs/sweep_DropTest-v1_sac
"""

import argparse
import json
import shutil
from pathlib import Path

import agents
from agents.export import POLICY_FILE, export_policy
from agents.policy import SEEDS_DIR, SEEDS_FILE, canonical_env_id, env_id_of
from baselines.targets import TARGET_BASELINES, agent_targets, format_target

#: The classical controllers ranked beside the policy: those its targets compare with, and Retraction's LQR.
COMPARE = {"DropTest": [*TARGET_BASELINES["DropTest"]], "Retraction": [*TARGET_BASELINES["Retraction"], "lqr"]}
#: The figures recorded per suite.
FIGURES = {
    "DropTest": ("mean_peak_ground_force_W", "mean_ideal_ratio", "bottoming_rate", "bounce_rate", "mean_efficiency"),
    "Retraction": ("force_rms_error", "peak_actuator_force", "uplock_rate", "mean_retraction_time"),
}


def check(source, suites=None, quick=False, out="results/ship", progress=False, policy=None) -> dict:
    """``{"policy", "rows", "figures", "targets", "ok", "name"}``: a policy on the benchmark, its targets checked.

    ``"targets"`` are :class:`baselines.targets.TargetResult` records; Retraction's are filtered to those whose
    ``suite`` is in ``suites`` (default ``nominal``; :func:`check_suites`); DropTest's all count.  ``policy``:
    ``source`` already loaded.
    """
    from baselines import benchmark

    policy = agents.load(source) if policy is None else policy
    env = policy.env_name
    check_suites(env, suites)
    (name,) = agents.register_agents([(f"ship-{policy.algo}", policy)])
    report = benchmark.run([env], COMPARE.get(env, []) + [name], quick=quick, out=out, plots=False, progress=progress)
    rows = report["rows"]
    targets = agent_targets(env, rows, [name])
    if env != "DropTest":
        wanted = suites or ("nominal",)
        targets = [t for t in targets if t.suite in wanted]
    keys = FIGURES.get(env, ())
    figures = {r["suite"]: {k: r[k] for k in keys if k in r} for r in rows if r["controller"] == name}
    ok = bool(targets) and all(t.holds for t in targets)
    return {"policy": policy, "rows": rows, "figures": figures, "targets": targets, "ok": ok, "name": name}


def check_suites(env: str, suites) -> None:
    """Refuse ``suites`` (``--suites``) that do not select Retraction targets: a name the benchmark does not run,
    or any suite for DropTest, whose targets all count (an ignored option would pass the check unread)."""
    if suites is None:
        return
    from baselines.benchmark import RETRACTION_SUITES

    if env != "Retraction":
        raise ValueError(f"--suites selects Retraction targets; {env}'s targets all count, got {','.join(suites)}")
    known = [suite.name for suite in RETRACTION_SUITES]
    unknown = [name for name in suites if name not in known]
    if unknown or not suites:
        raise ValueError(f"unknown Retraction suite(s) {unknown or suites}; known: {', '.join(known)}")


#: What a policy directory holds (:mod:`agents.policy`): a shipped policy replacing one leaves none of them behind.
POLICY_FILES = (POLICY_FILE, "model.zip", "vecnormalize.pkl", "train.json", SEEDS_FILE)


def destination(policy, dest=None) -> Path:
    """The policy directory ``policy`` ships to: ``dest``, default ``agents/policies/<Env>_<algo>``, checked.

    Raises:
        ValueError: ``dest`` holds a policy of another environment id (its ``train.json``), or ``policy`` is not
            of the id ``<Env>`` names (its ``-v0``) and no ``dest`` is given: the default directories are not
            versioned (``agents.load(algo, env_id=...)`` and the plugin take ``<Env>_<algo>`` to be ``-v0``'s).
    """
    env_id = canonical_env_id(policy.env_id)
    if dest is None:
        dest = agents.POLICY_DIR / f"{policy.env_name}_{policy.algo}"
        if env_id != env_id_of(policy.env_name):
            raise ValueError(
                f"the default destination {dest} is {env_id_of(policy.env_name)}'s (agents/policies/ is not "
                f"versioned), and this policy is {env_id}'s: pass --dest DIR"
            )
    dest = Path(dest)
    held = _held_env_id(dest)
    if held is not None and canonical_env_id(held) != env_id:
        raise ValueError(f"--dest {dest} holds a policy of {held}, not of {env_id}: ship it to another directory")
    return dest


def _held_env_id(dest: Path) -> str | None:
    """The env id of the policy ``dest`` holds (its ``train.json``), or ``None`` (no policy, or none recorded)."""
    record = dest / "train.json"
    return json.loads(record.read_text()).get("env_id") if record.exists() else None


def _clear_policy(dest: Path) -> None:
    """Remove the policy files (:data:`POLICY_FILES`) and training seeds a previous policy left in ``dest``."""
    for name in POLICY_FILES:
        (dest / name).unlink(missing_ok=True)
    shutil.rmtree(dest / SEEDS_DIR, ignore_errors=True)


def _copy_policy(source: Path, policy, dest: Path) -> dict:
    """The acting part (``policy.pt``) and ``vecnormalize.pkl`` of ``source`` into ``dest``, in place of the policy
    files it held; returns its ``train.json``, for a ``best/`` directory with the run's wall time, speed and
    command, and the run's validation record as ``run_validation`` (``final``, ``best``, ``history``: what the
    shipping rule reads).

    Raises:
        ValueError: ``source`` is ``dest`` or one of its seeds (clearing ``dest`` would delete what is shipped).
    """
    held, shipped = dest.resolve(), source.resolve()
    if shipped == held or held / SEEDS_DIR in (shipped, *shipped.parents):
        raise ValueError(f"cannot ship {source} into {dest}, which holds it: pass another --dest")
    dest.mkdir(parents=True, exist_ok=True)
    _clear_policy(dest)
    if (source / POLICY_FILE).exists():
        shutil.copy(source / POLICY_FILE, dest / POLICY_FILE)
    else:
        export_policy(policy.model, dest / POLICY_FILE)
    if (source / "vecnormalize.pkl").exists():
        shutil.copy(source / "vecnormalize.pkl", dest / "vecnormalize.pkl")
    meta = json.loads((source / "train.json").read_text())
    run = source.parent / "train.json"
    if source.name == "best" and run.exists():
        record = json.loads(run.read_text())
        for key in ("wall_time_s", "validation_wall_s", "env_steps_per_s", "command"):
            if key in record:
                meta[key] = record[key]
        meta["run_num_timesteps"] = record.get("num_timesteps")
        meta["run_validation"] = record.get("validation")
    meta.pop("files", None)
    return meta


def ship_seeds(runs: dict, dest) -> dict[int, Path]:
    """Ship the training seeds beside a policy: each run's ``best/`` (or the run) into ``dest/seeds/seed<k>/``.

    ``runs`` is ``{seed: run directory}`` (:func:`agents.evaluate.seed_runs`).  Each seed directory holds the
    acting part, ``vecnormalize.pkl`` and ``train.json`` with the run's validation record (``run_validation``:
    :func:`agents.evaluate.shipping_seed` reads it); :func:`agents.policy.policy_seeds` finds them, and the
    benchmark runs every seed through the agent's ``seed_factories``.
    """
    out = {}
    for seed, run in sorted(runs.items()):
        run = Path(run)
        source = run / "best" if (run / "best").is_dir() else run
        target = Path(dest) / SEEDS_DIR / f"seed{int(seed)}"
        meta = _copy_policy(source, agents.load(source), target)
        (target / "train.json").write_text(json.dumps(meta, indent=2) + "\n")
        out[int(seed)] = target
    return out


class NotTheRulesSeed(ValueError):
    """``source`` is not the run the shipping rule picks; :attr:`shipping` is the rule's choice all the same."""

    def __init__(self, message: str, shipping: dict):
        super().__init__(message)
        self.shipping = shipping


def check_shipping_rule(source, runs: dict, rule: str | None = None) -> dict:
    """The seed ``rule`` picks among ``runs`` (``{seed: run directory}``, :func:`agents.evaluate.seed_runs`), as
    :func:`agents.evaluate.shipping_seed` returns it, after checking that ``source`` (a run or its ``best/``) is
    that seed's run.

    Raises:
        NotTheRulesSeed: ``source`` is another seed's, or not one of ``runs`` (``--force`` ships it anyway, and
            the rule's choice is still recorded).
        ValueError: an unknown rule, or records without the value it ranks (nothing to force past).
    """
    from agents.evaluate import shipping_seed

    records = {int(seed): json.loads((Path(run) / "train.json").read_text()) for seed, run in runs.items()}
    shipping = shipping_seed(records, rule)
    source = Path(source)
    run = source.parent if source.name == "best" else source
    seed = int(json.loads((run / "train.json").read_text())["seed"])
    if seed not in runs or run.resolve() != Path(runs[seed]).resolve():
        raise NotTheRulesSeed(f"{source} is not one of the runs {sorted(runs)} it is shipped with", shipping)
    if seed != shipping["seed"]:
        raise NotTheRulesSeed(
            f"{source} is seed {seed}'s run; the rule stated before training picks seed {shipping['seed']} "
            f"({shipping['description']}): ship {runs[shipping['seed']]}",
            shipping,
        )
    return shipping


def ship(source, result: dict, dest=None, shipping: dict | None = None, forced: bool = False) -> Path:
    """Write the run's policy into ``dest`` (:func:`destination`: default ``agents/policies/<Env>_<algo>``) with
    the figures recorded, the shipping rule's choice (``shipping``, :func:`check_shipping_rule`) and whether a
    failed check was overridden (``forced``); a previous policy's files there are replaced, none left behind."""
    source = Path(source)
    policy = result["policy"]
    dest = destination(policy, dest)
    meta = _copy_policy(source, policy, dest)
    meta["benchmark"] = result["figures"]
    meta["targets"] = [t.as_dict() for t in result["targets"]]
    if shipping is not None:
        meta["shipping"] = {k: shipping[k] for k in ("rule", "seed", "description")}
    if forced:
        meta["forced"] = True
    (dest / "train.json").write_text(json.dumps(meta, indent=2) + "\n")
    return dest


def main(argv=None) -> int:
    from baselines import benchmark

    parser = argparse.ArgumentParser(prog="python -m agents.ship", description=__doc__.splitlines()[0])
    parser.add_argument("source", help="a run or policy directory (e.g. runs/DropTest_ppo_s0/best)")
    parser.add_argument("--suites", help="comma-separated suites whose Retraction targets must hold (default nominal)")
    parser.add_argument("--dest", help="policy directory (default agents/policies/<Env>_<algo>, for -v0 policies "
                        "only; one holding another env id's policy is refused)")  # fmt: skip
    parser.add_argument("--seeds", metavar="DIR", help="also ship the training seeds of DIR (agents.train --seeds' "
                        "or a sweep's directory) into DEST/seeds/seed<k>/")  # fmt: skip
    parser.add_argument("--combination", help="the sweep's combination, when --seeds has several")
    parser.add_argument("--rule", help="with --seeds, the shipping rule stated before training (default the median "
                        "seed, agents.evaluate.DEFAULT_RULE)")  # fmt: skip
    parser.add_argument("--force", action="store_true", help="ship even if a target or the shipping rule fails")
    parser.add_argument("--dry-run", action="store_true", help="check only")
    parser.add_argument("--torch-threads", type=int, default=1)
    args = parser.parse_args(argv)
    if args.rule and not args.seeds:
        parser.error("--rule picks among the seeds of --seeds")
    import torch

    torch.set_num_threads(args.torch_threads)
    policy = agents.load(args.source)
    suites = args.suites.split(",") if args.suites is not None else None
    try:
        check_suites(policy.env_name, suites)
        if not args.dry_run:
            destination(policy, args.dest)  # refused before the benchmark runs
    except ValueError as error:
        parser.error(str(error))
    shipping, forced = None, False
    if args.seeds:
        from agents.evaluate import seed_runs

        runs = seed_runs(args.seeds, args.combination)
        try:
            shipping = check_shipping_rule(args.source, runs, args.rule)
        except NotTheRulesSeed as error:
            if not args.force:
                print(f"not shipped: {error} (--force to ship anyway)")
                return 1
            shipping, forced = error.shipping, True
        except ValueError as error:  # a rule that picks nothing: no choice to record, none to override
            parser.error(str(error))
    result = check(args.source, suites, policy=policy)
    print(benchmark.format_table(result["rows"], markdown=False))
    for target in result["targets"]:
        print(format_target(target, env=False))
    if args.dry_run:
        return 0 if result["ok"] else 1
    if not (result["ok"] or args.force):
        print("not shipped: a target fails (--force to ship anyway)")
        return 1
    dest = ship(args.source, result, args.dest, shipping, forced or not result["ok"])
    print(f"shipped to {dest}")
    if args.seeds:
        seeds = ship_seeds(runs, dest)
        print(f"with its training seeds {', '.join(map(str, seeds))} in {dest / SEEDS_DIR}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
