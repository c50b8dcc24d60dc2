"""Training sweeps on Ray Tune: ``python -m agents.sweep``.

Every combination of a seed and a point of the ``--grid`` is one Ray Tune trial, and each trial is one
:func:`agents.train.train` run (the same function, with a :class:`agents.train.TrainConfig`), which writes its
run directory exactly as ``python -m agents.train --out DIR/<combination>/seed<k>`` would (``model.zip``,
``vecnormalize.pkl``, ``train.json``, ``best/``, ``checkpoints/``), plus ``trial.json`` (the worker's process id
and node, and how many times the trial started).  Each trial reports the validation figures to Tune at every
validation (through ``train``'s ``on_validation`` hook) and a final result; at the end the sweep writes one
table of results, ``DIR/sweep.json`` and ``DIR/sweep.md``, with the interquartile mean over the seeds of each figure
and its bootstrap interval (:func:`statistics`).

Example::

    python -m agents.sweep --env gear_env/DropTest-v0 --algo sac --conf-file agents/hyperparams/residual_knob_sac.yml \\
        --seeds 0-4 --grid learning_rate=1e-4,3e-4 --out runs/sweep_knob_sac

Options are those of ``python -m agents.train`` (``--timesteps``, ``--hyperparams``, ``--env-kwargs``,
``--eval-freq``, ``--eval-size``, ``--eval-suites``, ``--residual``, ``--torch-threads``, ...), applied to every
trial, except ``--seed`` and ``--out``, and:

* ``--seeds 0-4`` or ``0,2,5`` (ranges and lists mix: ``0-2,7``).
* ``--grid KEY=V1,V2`` (repeatable; every combination of the grids' values is run): ``KEY`` is a key of the YAML
  entry (as ``--hyperparams KEY:V``, e.g. ``learning_rate``, ``gamma``, ``train_freq``), ``env_kwargs.NAME`` (one
  environment keyword, the others as the YAML or ``--env-kwargs`` have them) or ``residual.FIELD`` (one field of
  the residual spec, nested with dots: ``residual.knob.high``).  Values are Python literals where they parse,
  else strings; commas inside brackets or quotes do not split (``train_freq=[450,'step'],1``).
* ``--out DIR`` (default ``runs/sweep_<Env>_<algo>``); Tune's own state is ``DIR/tune/``.
* ``--resume``: continue the interrupted sweep in ``DIR`` (``Tuner.restore``): finished trials are kept, the
  others (interrupted, or failed more than ``--max-failures`` times) start again from the beginning of their
  training.  The sweep is the one ``DIR/sweep_plan.json`` describes; the other options are not read again.
* ``--address ADDR`` (or ``RAY_ADDRESS``): the Ray cluster to run on; without it, a local Ray on this machine's
  cores, shut down at the end.
* ``--cpus-per-trial C`` (default 1: each trial reserves C CPUs through ``tune.with_resources``, at most the
  cluster's largest node's, as a trial runs on one node; torch runs on ``--torch-threads``, default 1),
  ``--max-failures N`` (default 3: a trial whose worker died, or that raised, is retried from the beginning up to
  N times, Tune's ``FailureConfig(max_failures=N)``).

Exit status: 0 when every trial finished, 1 when some failed for good, 130 when interrupted (resume with
``--resume``).  ``import agents`` and ``import agents.sweep`` do not import ray (it is imported when a sweep
runs; ``pip install -e ".[ray]"``).
"""

import argparse
import ast
import copy
import itertools
import json
import math
import os
import re
import shlex
import socket
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from agents.train import (
    HEADLINE,
    HYPERPARAMS_DIR,
    TrainConfig,
    checked_setup,
    config_from_args,
    headline,
    load_hyperparams,
    residual_entry,
)
from agents.train import parser as train_parser
from baselines._ray import check_cpus, limit_numba_threads, session

#: Tune's experiment directory under the sweep's directory.
EXPERIMENT = "tune"
#: The sweep's plan (every trial's configuration), written when it starts and read by ``--resume``.
PLAN = "sweep_plan.json"
#: Written by each trial in its run directory: the worker's pid and node, and the number of starts.
TRIAL_FILE = "trial.json"
#: Grid keys under these prefixes set one entry of the environment kwargs or of the residual spec.
NESTED = ("env_kwargs", "residual")
#: Grid keys a :class:`TrainConfig` field (the command line's option) overrides when it is set.
OVERRIDDEN_BY = {"n_timesteps": "timesteps", "n_envs": "n_envs", "env_kwargs": "env_kwargs", "residual": "residual"}
#: Confidence of the bootstrap intervals over the seeds.
CONFIDENCE = 0.95
#: What the statistics over the seeds are, as the table says it.
STATISTICS_NOTE = (
    "interquartile mean over the seeds of each final validation figure, with its 95 % bootstrap confidence "
    "interval (baselines.stats.iqm_interval: the seeds resampled with replacement; percentile interval; none "
    "with a single seed)"
)
#: A validation suite's normalized score, where the benchmark's summary has one (beside ``HEADLINE``'s figures).
SCORE_KEYS = ("mean_normalized_score",)


# The plan --------------------------------------------------------------------------------------------------


def parse_seeds(text: str) -> list[int]:
    """``"0-4"`` -> ``[0, 1, 2, 3, 4]``; ``"0,2,5"``; ``"0-2,7"``.  Duplicates are refused."""
    seeds = []
    for part in str(text).split(","):
        part = part.strip()
        first, dash, last = part.partition("-")
        try:
            if dash:
                low, high = int(first), int(last)
                if high < low:
                    raise ValueError
                seeds.extend(range(low, high + 1))
            else:
                seeds.append(int(part))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"seeds are N, N-M or a comma-separated list of them, got {text!r}"
            ) from None
    if any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"seeds must be distinct non-negative integers, got {text!r}")
    return seeds


def split_values(text: str) -> list[str]:
    """Split on the commas outside brackets and quotes: ``"[450,'step'],1"`` -> ``["[450,'step']", "1"]``."""
    values, depth, quote, start = [], 0, None, 0
    for i, char in enumerate(text):
        if quote:
            quote = None if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "([{":
            depth += 1
        elif char in ")]}":
            depth -= 1
        elif char == "," and depth == 0:
            values.append(text[start:i])
            start = i + 1
    values.append(text[start:])
    return [v.strip() for v in values]


def literal(text: str):
    """A Python literal where ``text`` parses as one (as ``agents.train.parse_pairs``), else the string."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def parse_grid(items) -> list[tuple[str, list[str]]]:
    """``["learning_rate=1e-4,3e-4", ...]`` -> ``[("learning_rate", ["1e-4", "3e-4"]), ...]`` (the values' text)."""
    grid = []
    for item in items or ():
        key, sep, values = item.partition("=")
        key = key.strip()
        if not sep or not key or not values.strip():
            raise ValueError(f"--grid takes KEY=V1,V2,..., got {item!r}")
        if key in {k for k, _ in grid}:
            raise ValueError(f"--grid {key} given twice")
        head, dot, rest = key.partition(".")
        if dot and (head not in NESTED or not all(rest.split("."))):
            raise ValueError(f"--grid {key}: dotted keys are {' or '.join(n + '.NAME' for n in NESTED)}")
        texts = split_values(values)
        if any(not t for t in texts) or len(set(texts)) != len(texts):
            raise ValueError(f"--grid {key}: empty or repeated values in {values!r}")
        grid.append((key, texts))
    return grid


def combination_name(pairs) -> str:
    """A directory name of a grid point, ``key=value__key=value`` (``default`` without a grid)."""
    if not pairs:
        return "default"
    text = "__".join(f"{key}={value}" for key, value in pairs)
    return re.sub(r"[^A-Za-z0-9._=+-]+", "-", text).strip("-")


def combinations(grid) -> list[dict]:
    """Every point of ``grid`` (:func:`parse_grid`): ``{"name", "overrides": {key: value}, "text": {key: text}}``."""
    keys = [key for key, _ in grid]
    points = []
    for texts in itertools.product(*(values for _, values in grid)):
        pairs = list(zip(keys, texts, strict=True))
        points.append(
            {"name": combination_name(pairs), "overrides": {k: literal(t) for k, t in pairs}, "text": dict(pairs)}
        )
    names = [p["name"] for p in points]
    if len(set(names)) != len(names):
        raise ValueError(f"grid points with the same directory name: {names}")
    return points


def _set_path(table: dict, path: list[str], value) -> dict:
    out = copy.deepcopy(table)
    node = out
    for name in path[:-1]:
        if not isinstance(node.get(name), dict):
            node[name] = {}
        node = node[name]
    node[path[-1]] = value
    return out


def trial_config(base: TrainConfig, overrides: dict, seed: int, out, tensorboard=None) -> TrainConfig:
    """``base`` with one grid point's ``overrides`` (:func:`combinations`), ``seed`` and run directory ``out``.

    A plain key overrides that YAML key (``hyperparams``, as ``--hyperparams``); ``env_kwargs.NAME`` sets one
    entry of the environment kwargs, the others as ``base.env_kwargs`` (``--env-kwargs``) or the YAML have them;
    ``residual.FIELD`` one field of the residual spec (``base.residual`` or the YAML's ``residual``).  The result
    is validated (:class:`TrainConfig`), and its :attr:`~TrainConfig.command` is the equivalent
    ``python -m agents.train`` command line (:func:`train_command`).
    """
    hyperparams = dict(base.hyperparams or {})
    env_kwargs, residual = base.env_kwargs, base.residual
    nested = {
        name: [(k.split(".")[1:], v) for k, v in overrides.items() if k.split(".")[0] == name and "." in k]
        for name in NESTED
    }
    hyperparams.update({k: v for k, v in overrides.items() if "." not in k})
    if any(nested.values()):
        raw = load_hyperparams(base.env_id, base.algo, base.conf_file)
        raw.update(hyperparams)
    if nested["env_kwargs"]:
        env_kwargs = dict(env_kwargs if env_kwargs is not None else raw.get("env_kwargs") or {})
        for path, value in nested["env_kwargs"]:
            env_kwargs = _set_path(env_kwargs, path, value)
    if nested["residual"]:
        if residual is None:
            residual = residual_entry(raw.get("residual"))
        for path, value in nested["residual"]:
            residual = _set_path(dict(residual), path, value)
    config = replace(
        base,
        seed=int(seed),
        out=str(out),
        hyperparams=hyperparams,
        env_kwargs=env_kwargs,
        residual=residual,
        tensorboard=None if tensorboard is None else str(tensorboard),
        progress=False,
    )
    return replace(config, command=train_command(config))


def train_command(config: TrainConfig) -> str:
    """The ``python -m agents.train`` command line that trains as ``config`` says (what ``train.json`` records)."""
    args = ["python", "-m", "agents.train", "--env", config.env_id, "--algo", config.algo, "--seed", str(config.seed)]
    optional = [
        ("--timesteps", config.timesteps),
        ("--n-envs", config.n_envs),
        ("--conf-file", config.conf_file),
        ("--eval-freq", config.eval_freq),
        ("--checkpoint-freq", config.checkpoint_freq),
    ]
    args += [item for flag, value in optional if value is not None for item in (flag, str(value))]
    args += ["--eval-size", str(config.eval_size), "--select", config.select, "--verbose", str(config.verbose)]
    if config.eval_suites:
        args += ["--eval-suites", ",".join(config.eval_suites)]
    hyperparams = dict(config.hyperparams or {})
    if config.residual is not None:  # TrainConfig.residual replaces the YAML's, as the hyperparams key would
        hyperparams["residual"] = dict(config.residual)
    if hyperparams:
        args += ["--hyperparams", *(f"{k}:{v!r}" for k, v in hyperparams.items())]
    if config.env_kwargs is not None:
        args += ["--env-kwargs", *(f"{k}:{v!r}" for k, v in config.env_kwargs.items())]
    if config.tensorboard:
        args += ["--tensorboard", str(config.tensorboard)]
    args += ["--device", config.device, "--torch-threads", str(config.torch_threads or 0), "--no-progress"]
    return shlex.join(args + ["--out", str(config.out)])


def _fields(config: TrainConfig) -> dict:
    """A :class:`TrainConfig` as JSON (``TrainConfig(**fields)`` rebuilds it)."""
    out = asdict(config)
    for name in ("out", "tensorboard", "conf_file"):
        out[name] = None if out[name] is None else str(out[name])
    out["eval_suites"] = None if config.eval_suites is None else list(config.eval_suites)
    return out


def _config(fields: dict) -> TrainConfig:
    fields = dict(fields)
    if fields.get("eval_suites") is not None:
        fields["eval_suites"] = tuple(fields["eval_suites"])
    return TrainConfig(**fields)


def plan(base: TrainConfig, seeds, grid, out, tensorboard=None) -> list[dict]:
    """Every trial of a sweep, in order (combination, then seed): ``{"combination", "overrides", "seed",
    "run_dir", "config"}`` with ``config`` the trial's :class:`TrainConfig` as JSON.

    ``out`` is the sweep's directory (made absolute: trials run in Tune's own working directories); each
    trial's run directory is ``out/<combination>/seed<k>``.  ``tensorboard``: a directory under which each trial
    logs to ``<combination>/seed<k>`` (``""``: inside its run directory, ``tb/``), or ``None``.
    """
    out = Path(out).resolve()
    if base.conf_file is not None:
        conf = Path(base.conf_file)
        base = replace(base, conf_file=str(conf.resolve() if conf.exists() else conf))
    # A grid key the command line sets too would be overridden in every trial: runs alike under other names.
    for key, _ in grid:
        option = OVERRIDDEN_BY.get(key)
        if option is not None and getattr(base, option) is not None:
            raise ValueError(
                f"--grid {key} would be overridden by --{option.replace('_', '-')} in every trial; "
                f"drop one of them{' (or grid ' + key + '.NAME)' if key in NESTED else ''}"
            )
    trials = []
    for point in combinations(grid):
        for index, seed in enumerate(seeds):
            run_dir = out / point["name"] / f"seed{seed}"
            tb = None
            if tensorboard is not None:
                tb = (
                    run_dir / "tb" if tensorboard == "" else Path(tensorboard).resolve() / point["name"] / f"seed{seed}"
                )
            config = trial_config(base, point["overrides"], seed, run_dir, tb)
            if index == 0:  # a misspelt key or suite fails here, before the plan is written or Ray starts
                try:
                    checked_setup(config)
                except ValueError as error:
                    raise ValueError(f"grid point {point['name']}: {error}") from error
            trials.append(
                {
                    "combination": point["name"],
                    "overrides": point["overrides"],
                    "grid_text": point["text"],
                    "seed": int(seed),
                    "run_dir": str(run_dir),
                    "config": _fields(config),
                }
            )
    return trials


# The trial -------------------------------------------------------------------------------------------------


def _flat(entry: dict) -> dict:
    """A validation entry as Tune metrics: ``timesteps``, ``score``, ``targets_met``, ``<suite>/<figure>``."""
    out = {k: entry[k] for k in ("timesteps", "score", "targets_met") if k in entry}
    for suite, row in entry.get("suites", {}).items():
        for key, value in row.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
                out[f"{suite}/{key}"] = value
    return out


def _locate_conf(conf_file):
    """The trial's YAML: the path the driver saw or, on a node without it, the shipped file of the same name."""
    if conf_file is None or Path(conf_file).exists():
        return conf_file
    shipped = HYPERPARAMS_DIR / Path(conf_file).name
    if shipped.exists():
        return str(shipped)
    raise FileNotFoundError(f"{conf_file} is not on this node ({socket.gethostname()}): workers need it at this path")


def run_trial(spec: dict, trials: dict) -> None:
    """One Ray Tune trial (a function trainable): ``agents.train.train`` of one :func:`plan` entry.

    ``spec`` is the trial's Tune config, its ``combination`` and ``seed`` (the grid Tune searches); ``trials`` the
    plan's entries by :func:`_key` (given by ``tune.with_parameters``: in Ray's object store, not in every config).

    Writes ``trial.json`` in the run directory first (the worker's pid and node, the start count), reports each
    validation's figures (:func:`_flat`, ``done=False``) and, at the end, the final result (``done=True``, the
    final and best validation entries, wall times, run directory).  A retried or resumed trial starts its training
    again from the beginning, in the same run directory.
    """
    from ray import tune

    from agents.train import train

    trial = trials[_key(spec["combination"], spec["seed"])]
    run_dir = Path(trial["run_dir"])
    run_dir.mkdir(parents=True, exist_ok=True)
    marker = run_dir / TRIAL_FILE
    previous = json.loads(marker.read_text()) if marker.exists() else {}
    info = {
        "combination": trial["combination"],
        "seed": trial["seed"],
        "pid": os.getpid(),
        "node": socket.gethostname(),
        "attempts": int(previous.get("attempts", 0)) + 1,
        "started": time.time(),
        "numba_threads": limit_numba_threads(),  # the trial's CPUs (its training runs in this thread)
    }
    marker.write_text(json.dumps(info, indent=2) + "\n")
    config = _config(trial["config"])
    config = replace(config, conf_file=_locate_conf(config.conf_file))
    start = time.perf_counter()
    record = train(config, on_validation=lambda entry: tune.report(dict(_flat(entry), done=False)))
    trial_wall = time.perf_counter() - start
    final, best = record["validation"]["final"], record["validation"]["best"]
    info.update(finished=time.time(), trial_wall_s=trial_wall)
    marker.write_text(json.dumps(info, indent=2) + "\n")
    tune.report(
        dict(
            _flat(final),
            done=True,
            final=json.dumps(final),  # as JSON text: Tune's loggers take numbers, and the table one cell each
            best=json.dumps(best),
            wall_time_s=record["wall_time_s"],
            trial_wall_s=trial_wall,
            num_timesteps=record["num_timesteps"],
            run_dir=str(run_dir),
            attempts=info["attempts"],
            node=info["node"],
        )
    )


def _key(combination: str, seed: int) -> str:
    return f"{combination}/seed{seed}"


def trial_name(trial) -> str:
    """Tune's name (and directory) of a trial: ``<combination>_seed<k>``."""
    return f"{trial.config['combination']}_seed{trial.config['seed']}"


def _progress_callback():
    from ray import tune

    class Progress(tune.Callback):
        """One line per trial that finishes, fails or is retried."""

        def on_trial_complete(self, iteration, trials, trial, **info):
            done = sum(t is trial or t.status == t.TERMINATED for t in trials)
            final = (trial.last_result or {}).get("final")
            figures = headline(json.loads(final)) if final else "no final result"
            print(f"finished {trial_name(trial)} ({done}/{len(trials)}): {figures}", flush=True)

        def on_trial_recover(self, iteration, trials, trial, **info):
            print(f"retrying {trial_name(trial)} from the start after a failure", flush=True)

        def on_trial_error(self, iteration, trials, trial, **info):
            print(f"failed {trial_name(trial)} for good (see {trial.path})", flush=True)

    return Progress()


# The sweep -------------------------------------------------------------------------------------------------


def _resources(cpus_per_trial) -> dict:
    return {"cpu": float(cpus_per_trial)}


def sweep(
    trials=None, out="runs/sweep", resume=False, cpus_per_trial=1, max_failures=3, address=None, command=None
) -> dict:
    """Run the ``trials`` of a :func:`plan` (or, with ``resume``, the interrupted sweep in ``out``) on Ray Tune.

    Connects to ``address`` (or ``RAY_ADDRESS``), starts a local Ray otherwise (and shuts it down at the end), or
    uses the Ray already initialized in this process.  Writes ``out/sweep.json`` and ``out/sweep.md``
    (:func:`write_table`) and returns the ``sweep.json`` content; ``"complete"`` says whether every trial finished.
    """
    from ray import tune

    out = Path(out).resolve()
    experiment = out / EXPERIMENT
    plan_path = out / PLAN
    if resume:
        if not plan_path.exists() or not tune.Tuner.can_restore(str(experiment)):
            raise FileNotFoundError(f"no sweep to resume in {out} (no {PLAN} or {EXPERIMENT}/)")
        stored = json.loads(plan_path.read_text())
    else:
        if experiment.exists() or plan_path.exists():
            raise FileExistsError(f"{out} already holds a sweep: --resume to continue it, or another --out")
        if not trials:
            raise ValueError("no trials")
        stored = {
            "command": command,
            "cpus_per_trial": cpus_per_trial,
            "max_failures": max_failures,
            "trials": trials,
            "invocations": [],
        }
    trials = stored["trials"]
    by_key = {_key(t["combination"], t["seed"]): t for t in trials}
    trainable = tune.with_resources(
        tune.with_parameters(run_trial, trials=by_key), _resources(stored["cpus_per_trial"])
    )
    with session(address) as (ray, _):
        t0, wall_start = time.perf_counter(), time.time()
        # Before the plan is written: Tune would keep a trial that no node can hold pending for ever.
        check_cpus(ray, "cpus_per_trial", stored["cpus_per_trial"], "trial")
        if not resume:
            out.mkdir(parents=True, exist_ok=True)
            plan_path.write_text(json.dumps(stored, indent=2) + "\n")
        run_config = tune.RunConfig(
            name=EXPERIMENT,
            storage_path=str(out),
            failure_config=tune.FailureConfig(max_failures=int(stored["max_failures"])),
            callbacks=[_progress_callback()],
            verbose=1,
        )
        if resume:
            tuner = tune.Tuner.restore(str(experiment), trainable, resume_unfinished=True, restart_errored=True)
        else:
            tuner = tune.Tuner(
                trainable,
                param_space={
                    "combination": tune.grid_search(list(dict.fromkeys(t["combination"] for t in trials))),
                    "seed": tune.grid_search(list(dict.fromkeys(t["seed"] for t in trials))),
                },
                tune_config=tune.TuneConfig(trial_name_creator=trial_name, trial_dirname_creator=trial_name),
                run_config=run_config,
            )
        grid = tuner.fit()
        results = [  # a trial that never started (an interrupted sweep) has no config and no result yet
            (by_key[_key(r.config["combination"], r.config["seed"])], r.metrics or {}, r.error)
            for r in grid
            if r.config
        ]
    stored["invocations"].append({"started": wall_start, "wall_time_s": time.perf_counter() - t0, "resume": resume})
    plan_path.write_text(json.dumps(stored, indent=2) + "\n")
    table = collect(stored, results)
    write_table(table, out)
    return table


def collect(stored: dict, results) -> dict:
    """``sweep.json``'s content: one record per finished trial, in plan order, and each combination's figures."""
    order = {(t["combination"], t["seed"]): i for i, t in enumerate(stored["trials"])}
    records, failed = {}, []
    for trial, metrics, error in results:
        key = (trial["combination"], trial["seed"])
        if metrics.get("done"):
            if key in records:
                raise RuntimeError(f"two results for {key}")
            records[key] = {
                "combination": trial["combination"],
                "overrides": trial["overrides"],
                "seed": trial["seed"],
                "run_dir": trial["run_dir"],
                "final": json.loads(metrics["final"]),
                "best": json.loads(metrics["best"]),
                "wall_time_s": metrics["wall_time_s"],
                "trial_wall_s": metrics["trial_wall_s"],
                "num_timesteps": metrics["num_timesteps"],
                "attempts": metrics["attempts"],
                "node": metrics["node"],
                "command": trial["config"]["command"],
            }
        elif error is not None:
            failed.append({"combination": trial["combination"], "seed": trial["seed"], "error": str(error)[:2000]})
    rows = [records[k] for k in sorted(records, key=order.__getitem__)]
    combos = []
    for name in dict.fromkeys(t["combination"] for t in stored["trials"]):
        mine = [r for r in rows if r["combination"] == name]
        overrides = next(t["overrides"] for t in stored["trials"] if t["combination"] == name)
        combos.append(
            {
                "combination": name,
                "overrides": overrides,
                "seeds": [r["seed"] for r in mine],
                "mean": _means(mine),
                "statistics": statistics(mine),
            }
        )
    wall = sum(i["wall_time_s"] for i in stored["invocations"])
    first = stored["trials"][0]["config"]
    return {
        "command": stored["command"],
        "env_id": first["env_id"],
        "algo": first["algo"],
        "conf_file": first["conf_file"],
        "timesteps": first["timesteps"],
        "seeds": sorted({t["seed"] for t in stored["trials"]}),
        "grid": _grid(stored["trials"]),
        "cpus_per_trial": stored["cpus_per_trial"],
        "max_failures": stored["max_failures"],
        "complete": len(rows) == len(stored["trials"]),
        "num_trials": len(stored["trials"]),
        "wall_time_s": wall,
        "invocations": stored["invocations"],
        "trials": rows,
        "failed": failed,
        "combinations": combos,
        "statistics_note": STATISTICS_NOTE,
    }


def _grid(trials) -> dict:
    grid: dict[str, list] = {}
    for trial in trials:
        for key, text in trial["grid_text"].items():
            if text not in grid.setdefault(key, []):
                grid[key].append(text)
    return grid


def _figures(entry: dict | None) -> dict:
    """The table's figures of a validation entry: return, targets met, each suite's headline figures."""
    if not entry:
        return {}
    out = {"return": entry["score"]}
    if "targets_met" in entry:
        out["targets met"] = entry["targets_met"]
    for suite, row in entry["suites"].items():
        for key in (*SCORE_KEYS, *HEADLINE):
            if key in row and row[key] is not None:
                out[f"{suite} {key.removeprefix('mean_')}"] = row[key]
    return out


def _means(rows) -> dict:
    """Per figure, the mean over ``rows``' seeds (final and best validation, wall time)."""
    out = {}
    for prefix, part in (("final", "final"), ("best", "best")):
        columns: dict[str, list] = {}
        for row in rows:
            for key, value in _figures(row[part]).items():
                columns.setdefault(key, []).append(value)
        out[prefix] = {k: float(np.mean(v)) for k, v in columns.items() if len(v) == len(rows)}
    if rows:
        out["wall_time_s"] = float(np.mean([r["wall_time_s"] for r in rows]))
    return out


def statistics(rows) -> dict:
    """Per final validation figure of ``rows`` (one combination's seeds), ``{"iqm", "ci_low", "ci_high",
    "num_seeds"}``: the interquartile mean over the seeds and its bootstrap interval
    (:func:`baselines.stats.iqm_interval` of the ``(seeds, 1)`` values: one stratum, so a plain bootstrap over
    the seeds; with fewer than 4 seeds the IQM trims nothing and is the mean; ``None`` bounds with one seed)."""
    from baselines.stats import iqm_interval

    columns: dict[str, list] = {}
    for row in rows:
        for key, value in _figures(row["final"]).items():
            if key != "targets met":
                columns.setdefault(key, []).append(float(value))
    out = {}
    for key, values in columns.items():
        if len(values) != len(rows):
            continue
        center, low, high = iqm_interval(np.array(values)[:, None], confidence=CONFIDENCE)
        finite = [None if math.isnan(v) else float(v) for v in (low, high)]
        out[key] = {"iqm": float(center), "ci_low": finite[0], "ci_high": finite[1], "num_seeds": len(values)}
    return out


def _interval_cell(key: str, figures: dict | None) -> str:
    """``IQM [low, high]`` of one figure of :func:`statistics` (``—`` without it)."""
    entry = (figures or {}).get(key)
    if entry is None:
        return "—"
    if entry["ci_low"] is None:
        return _cell(key, entry["iqm"])
    return f"{_cell(key, entry['iqm'])} [{_cell(key, entry['ci_low'])}, {_cell(key, entry['ci_high'])}]"


def _cell(key: str, value) -> str:
    if value is None:
        return "—"
    if key.endswith("_rate"):
        return f"{value:.1%}"
    if isinstance(value, int) or key == "targets met":
        return f"{value:g}"
    return f"{value:.4g}"


def write_table(table: dict, out) -> list[Path]:
    """``out/sweep.json`` (``table``) and ``out/sweep.md``: per combination, each seed's final and best validation
    figures, their mean over the seeds, and their interquartile mean with its bootstrap interval (:func:`statistics`;
    the summary's ``IQM [bootstrap CI]`` column is the return's)."""
    out = Path(out)
    (out / "sweep.json").write_text(json.dumps(table, indent=2) + "\n")
    lines = [
        f"# Sweep: {table['env_id']}, {table['algo']}",
        "",
        f"`{table['command']}`" if table["command"] else "",
        "",
        f"{len(table['trials'])} of {table['num_trials']} trials finished"
        + ("" if table["complete"] else " (incomplete: `--resume` continues it)")
        + f"; {table['cpus_per_trial']:g} CPU per trial; sweep wall time {table['wall_time_s']:.0f} s"
        + (f" over {len(table['invocations'])} invocations" if len(table["invocations"]) > 1 else "")
        + ".",
        "",
    ]
    if table["failed"]:
        lines += ["Failed: " + ", ".join(f"{f['combination']} seed {f['seed']}" for f in table["failed"]), ""]
    lines += ["## Summary", "", "Mean over the seeds of the final validation.", ""]
    keys = list(dict.fromkeys(k for c in table["combinations"] for k in c["mean"].get("final", {})))
    lines += [
        "| combination | seeds | " + " | ".join(keys) + " | return IQM [bootstrap CI] |",
        "|---|---|" + "---|" * len(keys) + "---|",
    ]
    for combo in table["combinations"]:
        means = combo["mean"].get("final", {})
        cells = [_cell(k, means.get(k)) for k in keys]
        iqm = _interval_cell("return", combo["statistics"])
        lines.append(f"| {combo['combination']} | {len(combo['seeds'])} | " + " | ".join(cells) + f" | {iqm} |")
    lines += ["", f"IQM [bootstrap CI]: {table['statistics_note']}.", ""]
    for combo in table["combinations"]:
        rows = [r for r in table["trials"] if r["combination"] == combo["combination"]]
        lines += [f"## {combo['combination']}", ""]
        if combo["overrides"]:
            lines += [", ".join(f"`{k}` = `{v!r}`" for k, v in combo["overrides"].items()), ""]
        final_keys = list(dict.fromkeys(k for r in rows for k in _figures(r["final"])))
        best_keys = [k for k in ("return", "targets met") if any(k in _figures(r["best"]) for r in rows)]
        header = [
            "seed",
            "steps",
            "wall s",
            *[f"final {k}" for k in final_keys],
            "best @ steps",
            *[f"best {k}" for k in best_keys],
            "run directory",
        ]
        lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for r in rows:
            final, best = _figures(r["final"]), _figures(r["best"])
            cells = [
                str(r["seed"]),
                f"{r['num_timesteps']:,}",
                f"{r['wall_time_s']:.0f}",
                *[_cell(k, final.get(k)) for k in final_keys],
                f"{r['best']['timesteps']:,}" if r["best"] else "—",
                *[_cell(k, best.get(k)) for k in best_keys],
                f"`{os.path.relpath(r['run_dir'], out)}`",
            ]
            lines.append("| " + " | ".join(cells) + " |")
        if rows:
            mean = combo["mean"]
            cells = [
                "mean",
                "",
                f"{mean['wall_time_s']:.0f}",
                *[_cell(k, mean["final"].get(k)) for k in final_keys],
                "",
                *[_cell(k, mean["best"].get(k)) for k in best_keys],
                "",
            ]
            lines.append("| " + " | ".join(f"**{c}**" if c else "" for c in cells) + " |")
            intervals = [_interval_cell(k, combo["statistics"]) for k in final_keys]
            cells = ["**IQM [CI]**", "", "", *intervals, *[""] * (len(best_keys) + 2)]
            lines.append("| " + " | ".join(cells) + " |")
        lines += [""]
    (out / "sweep.md").write_text("\n".join(lines).rstrip() + "\n")
    return [out / "sweep.json", out / "sweep.md"]


# The command line ------------------------------------------------------------------------------------------


def parser() -> argparse.ArgumentParser:
    """``python -m agents.sweep``: ``python -m agents.train``'s options (but ``--seed``, ``--out``) and the sweep's."""
    parser = argparse.ArgumentParser(
        prog="python -m agents.sweep",
        description=__doc__.splitlines()[0],
        parents=[train_parser()],
        conflict_handler="resolve",
    )
    parser.add_argument(
        "--seeds", "--seed", dest="seeds", type=parse_seeds, default=[0], help="seeds: 0-4, 0,2,5 or 0-2,7 (default 0)"
    )
    parser.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="sweep KEY (a YAML key, env_kwargs.NAME or residual.FIELD) over values (repeatable)",
    )
    parser.add_argument("--out", help="the sweep's directory (default runs/sweep_<Env>_<algo>)")
    parser.add_argument("--tensorboard", nargs="?", const="", help="TensorBoard logs (default: each run's tb/)")
    parser.add_argument("--no-progress", action="store_true", help=argparse.SUPPRESS)  # trials never show a bar
    parser.add_argument("--resume", action="store_true", help="continue the interrupted sweep in --out")
    parser.add_argument("--address", help="Ray cluster address (default RAY_ADDRESS, else a local Ray)")
    parser.add_argument("--cpus-per-trial", type=float, default=1.0, help="CPUs each trial reserves (default 1)")
    parser.add_argument("--max-failures", type=int, default=3, help="retries of a failed trial (default 3)")
    parser.set_defaults(verbose=0)
    return parser


def main(argv=None) -> int:
    options = parser()
    args = options.parse_args(argv)
    command = shlex.join(["python", "-m", "agents.sweep", *(sys.argv[1:] if argv is None else argv)])
    train_args = argparse.Namespace(**vars(args))
    train_args.seed, train_args.out, train_args.tensorboard = args.seeds[0], None, None
    base = config_from_args(train_args)
    out = Path(args.out or f"runs/sweep_{base.env_name}_{base.algo}")
    trials = None
    if not args.resume:
        if not (math.isfinite(args.cpus_per_trial) and args.cpus_per_trial > 0) or args.max_failures < -1:
            options.error("--cpus-per-trial must be a finite positive number and --max-failures -1 (no limit) or more")
        try:
            trials = plan(base, args.seeds, parse_grid(args.grid), out, args.tensorboard)
        except ValueError as error:
            options.error(str(error))
    table = sweep(trials, out, args.resume, args.cpus_per_trial, args.max_failures, args.address, command)
    print(
        f"\n{len(table['trials'])} of {table['num_trials']} trials finished in {table['wall_time_s']:.0f} s; "
        f"wrote {out}/sweep.json, sweep.md"
    )
    if table["complete"]:
        return 0
    if table["failed"]:
        print("failed: " + ", ".join(f"{f['combination']} seed {f['seed']}" for f in table["failed"]))
        return 1
    print(f"interrupted: resume with python -m agents.sweep --resume --out {out}")
    return 130


if __name__ == "__main__":
    raise SystemExit(main())
