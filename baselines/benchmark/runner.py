"""The benchmark's runner: :class:`Suite`, :class:`EnvBench`, the environments' table :data:`ENVS` and :func:`run`."""

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from baselines.controller import AGENT_LOADERS, AGENT_PREFIX, CONTROLLERS, controller_names, make_controller, rollout
from baselines.targets import TargetResult, agent_targets

__all__ = ["ENVS", "EnvBench", "Suite", "run", "seed_controllers"]


@dataclass(frozen=True)
class Suite:
    """One scenario suite: a nominal config, how many drops, and the randomization around it.

    Attributes:
        name: the suite's name in the leaderboard.
        config: the nominal configuration (what controllers are designed on).
        num_envs: sub-environments (one episode each), ``quick_num_envs`` under ``--quick``.
        ranges: randomization keywords of the environment (``sink_rate_range=...``).
        seed: the reset seed (sub-environment ``i`` gets ``seed + i``).
        description: one line for the report.
        env_id: the registered id the suite runs (``gear_env/DropTest-v1``); ``None``, the environment's ``-v0``.
        design_config: what the controllers are designed on, when it is not the plant's ``config`` (an
            in-service suite runs the in-service plant against controllers designed on the laboratory one).
    """

    name: str
    config: object
    num_envs: int = 1
    quick_num_envs: int | None = None
    ranges: dict = field(default_factory=dict)
    seed: int = 0
    description: str = ""
    env_id: str | None = None
    design_config: object = None

    def size(self, quick: bool) -> int:
        return self.quick_num_envs if quick and self.quick_num_envs else self.num_envs

    @property
    def design(self):
        """The config the controllers are designed on: :attr:`design_config`, else :attr:`config`."""
        return self.config if self.design_config is None else self.design_config

    def env_spec(self, env_name: str):
        """The :class:`gear_env.registry.EnvSpec` this suite runs, of the environment ``env_name``."""
        from gear_env.registry import spec

        return spec(self.env_id or env_name)


@dataclass
class EnvBench:
    """What the benchmark needs of an environment: its suites, how to build its vector env and the
    controllers' calibration, how to summarize episode metrics, its plots, its targets and its table.

    ``derive(rows, results)`` adds figures across rows and across each row's episodes once every run is done:
    ``results`` is :func:`run`'s, ``{(env, suite, controller): {"metrics", "trace", "seed_metrics"}}`` with the
    metrics dict of every episode.  ``scored_size(suite)`` is how many of a suite's first episodes are scored
    across training seeds (0: none): a controller with ``seed_factories`` (:func:`seed_controllers`) runs each
    of its seeds on those, into ``"seed_metrics"`` (one list of metrics per seed; ``None`` without seeds).
    """

    name: str
    suites: list
    make_env: Callable  # (suite, num_envs) -> vector env
    calibration: Callable  # (suite) -> dict of keyword arguments for the controller factories
    summarize: Callable  # (list of metrics dicts, suite) -> dict of row fields
    plots: Callable | None = None  # (out_dir, results) -> list of paths
    targets: Callable | None = None  # (rows) -> list of baselines.targets.TargetResult
    history_suites: tuple = ()  # suites whose observation history is kept for the plots
    table: tuple = ()  # columns of the leaderboard: (row key, header, format)
    unit: str = "episodes"  # what one member of a suite is, in the report ("drops")
    derive: Callable | None = None  # (rows, results) -> None: figures across rows and episodes (growth, scores)
    scored_size: Callable | None = None  # (suite) -> int: the first episodes the seed_factories run on (0: none)


def seed_controllers(env_name: str, name: str, config, **calibration) -> list:
    """One controller per training seed of controller ``name``, or ``[]`` for a controller trained once.

    A controller factory of :data:`baselines.controller.CONTROLLERS` (or an agent loader of
    :data:`baselines.controller.AGENT_LOADERS` for ``agent:<algo>``) may carry a ``seed_factories`` attribute:
    a list of factories called as the factory itself is, one per training seed.
    """
    if name.startswith(AGENT_PREFIX):
        loader = AGENT_LOADERS.get(name[len(AGENT_PREFIX) :])
        return [f(env_name, config, **calibration) for f in getattr(loader, "seed_factories", None) or ()]
    factory = CONTROLLERS.get(env_name, {}).get(name)
    return [f(config, **calibration) for f in getattr(factory, "seed_factories", None) or ()]


#: The environments of the benchmark, by name (filled by :mod:`baselines.benchmark` from its environment modules).
ENVS: dict[str, EnvBench] = {}


def run(envs=None, controllers=None, quick=False, out="results", plots=True, progress=True, command=None) -> dict:
    """Run the benchmark; returns ``{"rows", "targets", "wall_time", "files", "results", "skipped"}`` and writes
    the files to ``out`` (:func:`baselines.benchmark.report.write`).

    Args:
        envs: names of :data:`ENVS` (default all).
        controllers: controller names for every environment (default: each one's registered controllers and the
            ``agent:`` names loadable for it, :func:`baselines.controller.controller_names`).
        quick: the small Monte-Carlo suites.
        out: the output directory.
        plots: write the PNG plots.
        progress: show a progress bar.
        command: the command named in the provenance line of the Markdown tables (default: the equivalent
            ``python -m baselines.benchmark`` command line).

    ``"targets"`` is a list of :class:`baselines.targets.TargetResult`: each environment's targets, then its
    agents' (:func:`baselines.targets.agent_targets`) for the ``agent:`` controllers ranked.  ``"results"`` maps
    ``(env, suite, controller)`` to ``{"metrics", "trace", "seed_metrics"}``: every episode's metrics, the
    observation history (``None`` outside :attr:`EnvBench.history_suites`) and the seeds' episodes
    (:class:`EnvBench`).  ``"skipped"`` lists the ``(env, suite, controller)`` runs left out because the
    controller reads a wider observation than the suite's environment gives (a policy trained on a later
    version, on a suite of an earlier one); they have no row.
    """
    from tqdm.auto import tqdm

    from baselines.benchmark import report

    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    selected = [ENVS[e] for e in (envs or ENVS)]
    jobs = []
    for bench in selected:
        names = controllers or controller_names(bench.name)
        for suite in bench.suites:
            jobs += [(bench, suite, name) for name in names]
    results, rows, skipped = {}, [], []
    bar = tqdm(jobs, desc="benchmark", unit="run", disable=not progress)
    for bench, suite, name in bar:
        bar.set_postfix_str(f"{bench.name}/{suite.name}/{name}")
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            calibration = bench.calibration(suite)
            controller = make_controller(bench.name, name, suite.design, **calibration)
            if controller.obs_dim > suite.env_spec(bench.name).observation_size:
                # A policy of a later version (DropTest-v1's nine channels) cannot read an earlier one's.
                skipped.append((bench.name, suite.name, name))
                continue
            scored = min(bench.scored_size(suite), suite.size(quick)) if bench.scored_size else 0
            seeds = seed_controllers(bench.name, name, suite.design, **calibration) if scored else []
        env = bench.make_env(suite, suite.size(quick))
        metrics, trace = rollout(env, controller, seed=suite.seed, history=suite.name in bench.history_suites)
        env.close()
        seed_metrics = None
        if seeds:  # sub-environment i is reset with seed + i: the first `scored` drops of the suite, one batch
            env = bench.make_env(suite, scored)
            seed_metrics = [rollout(env, seed, seed=suite.seed)[0] for seed in seeds]
            env.close()
        summary = bench.summarize(metrics, suite)
        row = {"env": bench.name, "env_id": suite.env_spec(bench.name).id, "suite": suite.name, "controller": name}
        row.update(summary)
        row["wall_s"] = time.perf_counter() - t0
        rows.append(row)
        results[(bench.name, suite.name, name)] = {"metrics": metrics, "trace": trace, "seed_metrics": seed_metrics}
    bar.close()
    for bench in selected:
        if bench.derive:
            bench.derive(rows, results)

    targets: list[TargetResult] = []
    for bench in selected:
        if bench.targets:
            targets += bench.targets(rows)
        mine = [r for r in rows if r["env"] == bench.name]
        agents = list(dict.fromkeys(r["controller"] for r in mine if r["controller"].startswith(AGENT_PREFIX)))
        if agents:
            targets += agent_targets(bench.name, mine, agents)
    if command is None:
        command = report.command_line(envs, controllers, quick, out, plots)
    files = report.write(out, rows, targets, quick, command=command)
    if plots:
        for bench in selected:
            if bench.plots:
                files += bench.plots(out, results)
    wall = time.perf_counter() - start
    return {
        "rows": rows,
        "targets": targets,
        "wall_time": wall,
        "files": files,
        "results": results,
        "skipped": skipped,
    }
