"""Train a Stable-Baselines3 agent on a gear_env environment: ``python -m agents.train`` (``gear-env-train``).

Hyperparameters come from the rl-zoo3-format files ``agents/hyperparams/<algo>.yml`` (one entry per
environment id; the same files work with ``python -m rl_zoo3.train --gym-packages gear_env``); the
command line overrides them.  Training steps the environment's NATIVE vector env
(``gym.make_vec(..., autoreset_mode=SAME_STEP)``) through :class:`agents.vec_env.SB3VecEnv`, with
``VecMonitor`` and, where the YAML says ``normalize``, ``VecNormalize`` (saved with the model).

Every ``--eval-freq`` steps a validation callback runs the current deterministic policy on a fixed
validation set, the benchmark's own suites (:data:`baselines.benchmark.ENVS`) with seeds offset
from the benchmark's (:data:`VALIDATION_SEED_OFFSET`) and ``--eval-size`` members for the
Monte-Carlo suites, and reports the benchmark's figures (DropTest: peak ground force / W, over the
ideal, efficiency, bottoming rate) and checks the agent targets there, against the classical
controllers run on the same set; the best (``--select targets``: most targets met, then the mean
validation return; ``--select return``: the return alone) is kept in ``OUT/best/``.

Writes to ``--out`` (default ``runs/<Env>_<algo>_s<seed>``): ``model.zip``, ``vecnormalize.pkl``
(with ``normalize``), ``train.json`` (command, seed, timesteps, wall time, speed, hyperparameters,
observation calibration, validation history and final figures), ``best/`` (the same three files for
the best validated model), ``checkpoints/`` and, with ``--tensorboard``, TensorBoard logs.

With ``--seeds 0-4`` (ranges and lists as :func:`agents.sweep.parse_seeds` reads them: ``0,2,5``, ``0-2,7``;
not with ``--seed``) the same configuration is trained once per seed, one after the other, into
``OUT/seed<k>/`` (default ``OUT`` ``runs/<Env>_<algo>``), and ``OUT/seeds.json`` lists the runs
(:func:`train_seeds`); ``python -m agents.evaluate --sweep OUT`` gives their statistics over the seeds.
``python -m agents.sweep`` trains the seeds in parallel (on Ray Tune) in the same layout, one level deeper
(``OUT/<combination>/seed<k>``).

Example::

    python -m agents.train --env gear_env/DropTest-v0 --algo ppo --timesteps 2000000 --seed 0
    python -m agents.train --env gear_env/DropTest-v0 --algo ppo --timesteps 2000000 --seeds 0-4

or from Python, with a :class:`TrainConfig` (validated when made)::

    from agents.train import TrainConfig, train

    record = train(TrainConfig("gear_env/DropTest-v0", "ppo", timesteps=2_000_000, seed=0))
"""

import argparse
import ast
import importlib
import inspect
import json
import math
import shlex
import sys
import time
import warnings
from collections.abc import Mapping
from dataclasses import KW_ONLY, dataclass, field, replace
from pathlib import Path

import numpy as np

from agents.policy import ALGOS, AgentPolicy, algo_class, env_id_of, env_name, jsonable
from gear_env import registry
from gear_env.envs.checks import check_count

HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"
#: Validation seeds are the benchmark suite's seed plus this: a fixed set, disjoint from the test set where the suite
#: draws (a suite of one fixed drop has nothing to draw, and on the noise-free laboratory plant validates on its
#: test drop; docs/agents/index.md, "Model selection").
VALIDATION_SEED_OFFSET = 100_000
#: rl-zoo3 keys this trainer cannot honour on a native vector env (per-env gym wrappers, frame stacks).
UNSUPPORTED = ("frame_stack", "env_wrapper", "vec_env_wrapper", "callback")
#: How the validation callback ranks models (:meth:`Validation.rank`).
SELECT = ("targets", "return")
#: Figures printed first in the validation line, when present.
HEADLINE = (
    "mean_peak_ground_force_W",
    "mean_ideal_ratio",
    "mean_efficiency",
    "bottoming_rate",
    "mean_force_rms_error",
    "mean_peak_actuator_force",
    "mean_rms_error",
)


# Hyperparameters -------------------------------------------------------------------------------------------


def hyperparams_file(algo: str) -> Path:
    return HYPERPARAMS_DIR / f"{algo}.yml"


def load_hyperparams(env_id: str, algo: str, conf_file=None) -> dict:
    """The YAML entry of ``env_id`` (or ``default``) in ``conf_file`` (default ``agents/hyperparams/<algo>.yml``)."""
    import yaml

    path = Path(conf_file) if conf_file else hyperparams_file(algo)
    table = yaml.safe_load(path.read_text()) or {}
    if env_id in table:
        return dict(table[env_id])
    if "default" in table:
        return dict(table["default"])
    raise KeyError(f"no hyperparameters for {env_id!r} in {path}")


def parse_pairs(items) -> dict:
    """rl-zoo3's ``key:value`` command-line pairs; values are Python literals when they parse, else strings."""
    out = {}
    for item in items or ():
        key, sep, value = item.partition(":")
        if not sep:
            raise ValueError(f"expected key:value, got {item!r}")
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            out[key] = value
    return out


def _eval_kwargs(text: str) -> dict:
    """rl-zoo3 evaluates ``policy_kwargs`` strings; the same names are available here (``nn``, ``th``)."""
    import torch as th
    from torch import nn

    return eval(text, {"nn": nn, "th": th, "dict": dict})  # noqa: S307  (trusted config files, as rl-zoo3)


#: The correction bound of ``--residual BASE`` without ``--residual-scale``.
RESIDUAL_SCALE = 0.3


def residual_entry(value) -> dict:
    """A YAML entry's ``residual`` value as a dict (``{}`` for none); a string is evaluated, as ``policy_kwargs``."""
    if isinstance(value, str):
        return dict(_eval_kwargs(value))
    return dict(value or {})


def _schedule(value):
    from stable_baselines3.common.utils import LinearSchedule

    if isinstance(value, str):
        kind, _, initial = value.partition("_")
        if kind != "lin":
            raise ValueError(f"unknown schedule {value!r} (rl-zoo3 knows lin_<value>)")
        return LinearSchedule(float(initial), 0.0, 1.0)
    return value


@dataclass
class Setup:
    """A YAML entry turned into what the trainer needs."""

    algo: str
    env_id: str
    n_envs: int
    n_timesteps: int
    model_kwargs: dict
    normalize: dict | None
    env_kwargs: dict
    raw: dict = field(default_factory=dict)
    residual: dict | None = None
    member_seeds: str = "sb3"


def prepare(env_id: str, algo: str, hyperparams: dict, n_envs=None, timesteps=None, env_kwargs=None) -> Setup:
    """Pre-process a YAML entry the way rl-zoo3's ``ExperimentManager`` does (schedules, ``normalize`` with the
    algorithm's gamma, ``policy_kwargs`` strings, action noise, ``train_freq`` lists)."""
    raw = dict(hyperparams)
    hp = dict(hyperparams)
    bad = [k for k in UNSUPPORTED if k in hp]
    if bad:
        raise ValueError(f"{', '.join(bad)}: not supported on the native vector env (use rl_zoo3.train)")
    hp.pop("monitor_kwargs", None)
    n = int(n_envs or hp.pop("n_envs", 1))
    hp.pop("n_envs", None)
    steps = int(timesteps or float(hp.pop("n_timesteps")))
    hp.pop("n_timesteps", None)
    kwargs = dict(hp.pop("env_kwargs", None) or {})
    if env_kwargs is not None:  # as rl-zoo3: the command line replaces the file's env_kwargs
        kwargs = dict(env_kwargs)
    # How the run's seed seeds the training members (agents.vec_env.MEMBER_SEEDS): not an SB3 keyword.
    member_seeds = hp.pop("member_seeds", "sb3")
    residual = residual_entry(hp.pop("residual", None))  # residual RL (agents.residual): not an SB3 keyword
    if residual:
        from agents.residual import residual_spec

        residual = residual_spec(**residual)
    else:
        residual = None
    normalize = hp.pop("normalize", False)
    if isinstance(normalize, str):
        normalize = _eval_kwargs(normalize)
    if normalize is True:
        normalize = {}
    if isinstance(normalize, dict):
        normalize = dict(normalize)
        if "gamma" in hp:
            normalize["gamma"] = hp["gamma"]
    else:
        normalize = None
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in hp:
            hp[key] = _schedule(hp[key])
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if isinstance(hp.get(key), str):
            hp[key] = _eval_kwargs(hp[key])
    if isinstance(hp.get("replay_buffer_class"), str):
        hp["replay_buffer_class"] = _import(hp["replay_buffer_class"])
    if "policy" in hp and "." in str(hp["policy"]):
        hp["policy"] = _import(hp["policy"])
    noise = hp.pop("noise_type", None)
    noise_std = hp.pop("noise_std", None)
    if noise is not None:
        from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

        # One action everywhere in this package; SB3 broadcasts the noise over the vector env.
        cls = OrnsteinUhlenbeckActionNoise if "ornstein-uhlenbeck" in noise else NormalActionNoise
        if "normal" not in noise and cls is NormalActionNoise:
            raise ValueError(f"unknown noise_type {noise!r}")
        hp["action_noise"] = cls(mean=np.zeros(1), sigma=float(noise_std) * np.ones(1))
    return Setup(algo, env_id, n, steps, hp, normalize, kwargs, raw, residual, member_seeds)


def _import(path: str):
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


# Environments ----------------------------------------------------------------------------------------------


def env_arguments(env_kwargs: dict | None) -> dict:
    """``env_kwargs`` as the environments take them: the YAML's (and JSON's) lists as tuples (the ranges)."""
    return {k: (tuple(v) if isinstance(v, list) else v) for k, v in (env_kwargs or {}).items()}


def make_vec_env(
    env_id: str,
    n_envs: int,
    env_kwargs: dict | None = None,
    record_metrics: bool = False,
    residual: dict | None = None,
    member_seeds: str = "sb3",
):
    """The native vector env as an SB3 ``VecEnv`` (``SAME_STEP`` autoreset, ``member_seeds`` as
    :class:`agents.vec_env.SB3VecEnv` takes it) under ``VecMonitor``.

    With ``residual`` (:func:`agents.residual.residual_spec`), actions are corrections to the base
    controller, designed as the benchmark designs it (:func:`agents.residual.base_design_config`) with the benchmark's
    calibration of the vector env's config (:class:`agents.residual.ResidualVecEnv`, directly on the
    raw-observation env).
    """
    import gymnasium as gym
    from gymnasium.vector import AutoresetMode
    from stable_baselines3.common.vec_env import VecMonitor

    import gear_env  # noqa: F401  (registers the environments)
    from agents.vec_env import SB3VecEnv

    kwargs = env_arguments(env_kwargs)
    kwargs.setdefault("record_metrics", record_metrics)
    vec = gym.make_vec(env_id, num_envs=n_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
    venv = SB3VecEnv(vec, member_seeds)
    if residual:
        from agents.residual import ResidualVecEnv, make_base

        calibration = controller_calibration(env_id, env_kwargs, vec.config)
        base = make_base(env_id, residual, vec.config, **calibration)
        features, shaping = bool(residual.get("features")), residual.get("shaping")
        twin = None
        if (shaping or {}).get("base_difference"):  # the base alone on the same scenarios, for the difference reward
            from agents.residual import BaseTwin

            twin_env = gym.make_vec(env_id, num_envs=n_envs, autoreset_mode=AutoresetMode.DISABLED, **kwargs)
            twin = BaseTwin(twin_env.core, make_base(env_id, residual, vec.config, **calibration))
        gate = residual.get("gate")
        venv = ResidualVecEnv(venv, base, residual["scale"], features=features, shaping=shaping, gate=gate, twin=twin,
                              knob=residual.get("knob"), raw=residual.get("raw", True))  # fmt: skip
    return VecMonitor(venv)


def controller_calibration(env_id: str, env_kwargs: dict, config) -> dict:
    """The benchmark's controller calibration (``bench.calibration``) of a training env's config and ranges."""
    bench = _bench(env_name(env_id))
    if bench is None:
        return {}
    from baselines.benchmark import Suite

    return bench.calibration(Suite("train", config, ranges=_ranges(env_kwargs)))


def _bench(name: str):
    """The benchmark's :class:`EnvBench` of ``name``, or ``None`` (no suites for it yet).

    Imported here, not at the top, for its cost; a missing dependency of the benchmark (the ``control`` extra,
    which ``rl`` includes) raises rather than quietly training without the benchmark's calibration and
    validation.
    """
    from baselines import benchmark

    return benchmark.ENVS.get(name)


def _ranges(env_kwargs: dict) -> dict:
    return {k: tuple(v) for k, v in (env_kwargs or {}).items() if k.endswith("_range") and v is not None}


def training_calibration(env_id: str, env_kwargs: dict, config=None):
    """The benchmark's controller calibration of the training environment (JSON-able), or ``None``.

    Stored in ``train.json``: :func:`agents.observation_adapter` maps a suite's observations onto it.
    """
    bench = _bench(env_name(env_id))
    if bench is None:
        return None
    from baselines.benchmark import Suite

    config = config if config is not None else bench.suites[0].config
    try:
        return jsonable(bench.calibration(Suite("train", config, ranges=_ranges(env_kwargs))))
    except Exception as error:  # an environment whose calibration needs more than a suite
        warnings.warn(f"no observation calibration for {env_id}: {error}", stacklevel=2)
        return None


class Validation:
    """A fixed validation set: the benchmark's suites of the environment, reseeded, or the training distribution.

    Where the environment has agent targets (:func:`baselines.targets.agent_targets`), each run also checks
    them on the validation set, against the classical controllers they name
    (:data:`baselines.targets.TARGET_BASELINES`, run once on the same suites), and :meth:`rank` puts the
    number of targets met before the return (``select="targets"``): the return, with its shaping bonuses
    and penalties, can prefer a model that misses a target the benchmark checks.

    Args:
        env_id: the environment id.
        env_kwargs: the training env's kwargs (used only without benchmark suites).
        size: members of each multi-drop suite (Monte-Carlo), at most the suite's own size.
        suites: names of the benchmark suites to use (default: all those of ``env_id``'s version or a later one:
            a later version's observation extends an earlier one's, so a ``-v1`` policy cannot act on a ``-v0``
            suite).
        seed_offset: added to each suite's seed.
        select: ``"targets"`` (targets met, then return) or ``"return"`` (the mean return alone).
    """

    def __init__(
        self, env_id, env_kwargs=None, size=64, suites=None, seed_offset=VALIDATION_SEED_OFFSET, select="targets"
    ):
        if select not in SELECT:
            raise ValueError(f"select must be one of {SELECT}, got {select!r}")
        self.select = select
        self._baseline_rows = None
        self.env_id = env_id
        self.env_name = env_name(env_id)
        self.bench = _bench(self.env_name)
        self.env_kwargs = dict(env_kwargs or {})
        self.size = check_count("size", size)
        self.seed_offset = int(seed_offset)
        if self.bench is not None:
            from gear_env.registry import spec

            width = spec(env_id).observation_size
            readable = [s for s in self.bench.suites if s.env_spec(self.env_name).observation_size >= width]
            known = [s.name for s in readable]
            if isinstance(suites, str):
                suites = [suites]  # one name, not its letters
            unknown = [] if suites is None else [name for name in suites if name not in known]
            if unknown or (suites is not None and not suites):
                raise ValueError(
                    f"no validation suites {unknown or suites!r} for {env_id} (a suite of an earlier version than "
                    f"the policy's has a narrower observation); known: {known}"
                )
            chosen = [s for s in readable if suites is None or s.name in suites]
            self.suites = [replace(s, seed=s.seed + self.seed_offset) for s in chosen]
        else:
            self.suites = None

    def describe(self) -> list[dict]:
        if self.suites is None:
            return [{"name": "training_distribution", "num_envs": self.size, "seed": self.seed_offset}]
        return [{"name": s.name, "num_envs": min(s.num_envs, self.size), "seed": s.seed} for s in self.suites]

    def run(self, policy: AgentPolicy) -> dict:
        """``{"score": mean validation return (higher is better), "suites": {name: summary + mean_return}}``, plus
        ``"targets"`` (``[{"target", "holds", "detail"}]``) and ``"targets_met"`` where the environment has targets."""
        out = {}
        if self.suites is None:
            import gymnasium as gym

            kwargs = env_arguments(self.env_kwargs)
            env = gym.make_vec(self.env_id, num_envs=self.size, record_metrics=True, **kwargs)
            controller = policy.controller(None, name="validation")
            metrics, returns = _episodes(env, controller, self.seed_offset)
            env.close()
            summary = {"num_episodes": len(metrics)}
            for key in metrics[0]:
                values = np.array([m[key] for m in metrics], dtype=float)
                summary[f"mean_{key}"] = float(np.nanmean(values)) if np.isfinite(values).any() else math.nan
            out["training_distribution"] = dict(summary, mean_return=float(np.mean(returns)))
        else:
            for suite in self.suites:
                calibration = self.bench.calibration(suite)
                controller = policy.controller(suite.design, name="validation", **calibration)
                env = self.bench.make_env(suite, min(suite.num_envs, self.size))
                metrics, returns = _episodes(env, controller, suite.seed)
                env.close()
                out[suite.name] = dict(self.bench.summarize(metrics, suite), mean_return=float(np.mean(returns)))
        score = float(np.mean([row["mean_return"] for row in out.values()]))
        figures = {"score": score, "suites": out}
        targets = self.targets(out)
        if targets:
            figures["targets"] = targets
            figures["targets_met"] = sum(t["holds"] for t in targets)
        return figures

    def targets(self, summaries: dict) -> list[dict]:
        """The agent targets on the validation set for these suite ``summaries`` of the agent (``[]``: none)."""
        from baselines.controller import AGENT_PREFIX
        from baselines.targets import TARGET_BASELINES, agent_targets

        baselines = TARGET_BASELINES.get(self.env_name)
        if self.suites is None or not baselines:
            return []
        if self._baseline_rows is None:  # the targets are the -v0 suites' (agent_targets): run only those
            self._baseline_rows = [
                dict(self._baseline_summary(suite, name), suite=suite.name, controller=name)
                for suite in self.suites
                if suite.env_spec(self.env_name).version == 0
                for name in baselines
            ]
        name = AGENT_PREFIX + "validation"
        rows = self._baseline_rows + [dict(row, suite=suite, controller=name) for suite, row in summaries.items()]
        return [
            {"target": r.target, "holds": bool(r.holds), "detail": r.detail}
            for r in agent_targets(self.env_name, rows, [name])
        ]

    def _baseline_summary(self, suite, name: str) -> dict:
        from baselines.controller import make_controller, rollout

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            controller = make_controller(self.env_name, name, suite.design, **self.bench.calibration(suite))
        env = self.bench.make_env(suite, min(suite.num_envs, self.size))
        metrics, _ = rollout(env, controller, seed=suite.seed)
        env.close()
        return self.bench.summarize(metrics, suite)

    def rank(self, figures: dict) -> tuple:
        """Sort key of validation ``figures`` (higher is better)."""
        if self.select == "targets":
            return (figures.get("targets_met", 0), figures["score"])
        return (figures["score"],)


def _episodes(env, controller, seed):
    """One episode per member under ``controller``: metrics (as :func:`baselines.controller.rollout`) and returns."""
    n = env.num_envs
    obs, _ = env.reset(seed=seed)
    controller.reset(n)
    done = np.zeros(n, dtype=bool)
    returns = np.zeros(n)
    results = [None] * n
    while not done.all():
        obs, reward, terminated, truncated, info = env.step(controller.act(obs))
        returns += np.where(done, 0.0, reward)
        ended = (terminated | truncated) & ~done
        if ended.any():
            for i in np.flatnonzero(ended):
                results[i] = {k: v[i].item() for k, v in info["metrics"].items() if not k.startswith("_")}
            done |= ended
            controller.reset_envs(ended)
    return results, returns


def headline(figures: dict) -> str:
    """One line of validation figures."""
    parts = []
    for name, row in figures["suites"].items():
        keys = [k for k in HEADLINE if k in row][:4] or [k for k, v in row.items() if isinstance(v, float)][:3]
        values = ", ".join(f"{k.removeprefix('mean_')} {_fmt(row[k], k)}" for k in keys)
        parts.append(f"{name}: {values}")
    met = f" | targets {figures['targets_met']}/{len(figures['targets'])}" if figures.get("targets") else ""
    return f"return {figures['score']:.4f}{met} | " + " | ".join(parts)


def _fmt(value, key):
    return f"{value:.1%}" if key.endswith("_rate") else f"{value:.4g}"


# Callbacks -------------------------------------------------------------------------------------------------


def _validation_callback_class():
    from stable_baselines3.common.callbacks import BaseCallback

    class ValidationCallback(BaseCallback):
        """Every ``eval_freq`` environment steps: validate, log ``validation/...``, keep the best in ``best_dir``."""

        def __init__(self, validation: Validation, eval_freq: int, best_dir: Path, meta: dict, verbose: int = 1,
                     on_validation=None):  # fmt: skip
            super().__init__(verbose)
            self.validation = validation
            self.on_validation = on_validation
            self.eval_freq = int(eval_freq)
            self.best_dir = Path(best_dir)
            self.meta = meta
            self.history: list[dict] = []
            self.best: dict | None = None
            self._last = 0

        def _on_step(self) -> bool:
            if self.eval_freq > 0 and self.num_timesteps - self._last >= self.eval_freq:
                self.evaluate()
            return True

        def evaluate(self) -> dict:
            self._last = self.num_timesteps
            vec_normalize = self.model.get_vec_normalize_env()
            policy = AgentPolicy.from_training(
                self.model, vec_normalize, self.meta["algo"], self.meta["env_id"], self.meta
            )
            t0 = time.perf_counter()
            figures = self.validation.run(policy)
            entry = {"timesteps": int(self.num_timesteps), "wall_s": time.perf_counter() - t0, **figures}
            self.history.append(entry)
            self.logger.record("validation/score", figures["score"])
            if "targets_met" in figures:
                self.logger.record("validation/targets_met", figures["targets_met"])
            for suite, row in figures["suites"].items():
                for key, value in row.items():
                    if isinstance(value, (int, float)) and math.isfinite(value):
                        self.logger.record(f"validation/{suite}/{key}", value)
            improved = self.best is None or self.validation.rank(figures) > self.validation.rank(self.best)
            if improved:
                self.best = entry
                self.best_dir.mkdir(parents=True, exist_ok=True)
                self.model.save(self.best_dir / "model.zip")
                if vec_normalize is not None:
                    vec_normalize.save(str(self.best_dir / "vecnormalize.pkl"))
                meta = dict(self.meta, checkpoint="best", num_timesteps=int(self.num_timesteps), validation=entry)
                (self.best_dir / "train.json").write_text(json.dumps(_clean(meta), indent=2) + "\n")
            if self.verbose:
                mark = " (best)" if improved else ""
                print(f"validation @ {self.num_timesteps:,} steps: {headline(figures)}{mark}", flush=True)
            if self.on_validation is not None:
                self.on_validation(dict(entry, best=improved))
            return entry

    return ValidationCallback


def _clean(value):
    """JSON-safe: NaN and infinities as ``None``, NumPy values as Python ones."""
    value = jsonable(value)
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


# Training --------------------------------------------------------------------------------------------------


def _check(name: str, ok: bool, value, expected: str) -> None:
    if not ok:
        raise ValueError(f"TrainConfig.{name} must be {expected}, got {value!r}")


def _is_int(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


@dataclass(frozen=True)
class TrainConfig:
    """What :func:`train` does: one training run.

    Frozen and validated when made (``ValueError`` naming the field and its value); use
    :func:`dataclasses.replace` for a variant, which validates again.  ``env_id`` is stored as the registered
    id and ``algo`` in lower case; ``hyperparams``, ``env_kwargs`` and ``residual`` are copied.  Only ``env_id``
    and ``algo`` may be given by position.

    Attributes:
        env_id: a registered id (``gear_env/DropTest-v0``) or the short name (``DropTest``).
        algo: ``ppo``, ``sac`` or ``td3``.
        timesteps: environment steps (default: the YAML's ``n_timesteps``).
        seed: seeds torch, NumPy and the environment (member ``i`` gets ``seed + i``).
        n_envs: vector env members (default: the YAML's ``n_envs``).
        out: output directory (default ``runs/<Env>_<algo>_s<seed>``: :attr:`out_dir`).
        tensorboard: a TensorBoard log directory, or ``None``.
        conf_file: the YAML file (default ``agents/hyperparams/<algo>.yml``).
        hyperparams: overrides of YAML keys (rl-zoo3's ``--hyperparams``).
        env_kwargs: replaces the YAML's ``env_kwargs`` (rl-zoo3's ``--env-kwargs``; ``None`` keeps the YAML's).
        eval_freq: validate every this many environment steps (default ``timesteps // 10``; 0: only at the end).
        eval_size: members of each Monte-Carlo validation suite.
        eval_suites: the benchmark suites to validate on (default all; a string is a comma-separated list).
        select: how ``best/`` is chosen (:meth:`Validation.rank`): ``"targets"`` or ``"return"``.
        checkpoint_freq: checkpoint every this many steps (default ``timesteps // 5``; 0: none).
        progress: SB3's progress bar (tqdm + rich).
        verbose: SB3 verbosity (1: the logger table) and the validation lines.
        device: torch device.
        torch_threads: ``torch.set_num_threads`` (default 1: these networks are small, and intra-op threads
            fighting the simulator's and other processes' threads cost up to 30x on a 2-core machine;
            ``None`` or 0 leaves torch's default).
        command: the command line recorded in ``train.json``.
        residual: residual RL, ``{"base": controller name, "scale": s}`` (overrides the YAML's
            ``residual`` key; ``{}`` turns it off): the policy's action is a correction in ``[-1, 1]``
            added as ``scale ×`` to the base controller's (:mod:`agents.residual`); recorded in
            ``train.json`` and applied by :meth:`agents.AgentPolicy.controller`.
    """

    env_id: str = "gear_env/DropTest-v0"
    algo: str = "ppo"
    _: KW_ONLY
    timesteps: int | None = None
    seed: int = 0
    n_envs: int | None = None
    out: str | Path | None = None
    tensorboard: str | Path | None = None
    conf_file: str | Path | None = None
    hyperparams: dict | None = None
    env_kwargs: dict | None = None
    eval_freq: int | None = None
    eval_size: int = 64
    eval_suites: tuple[str, ...] | None = None
    select: str = "targets"
    checkpoint_freq: int | None = None
    progress: bool = True
    verbose: int = 1
    device: str = "cpu"
    torch_threads: int | None = 1
    command: str | None = None
    residual: dict | None = None

    def __post_init__(self):
        def set_(name, value):
            object.__setattr__(self, name, value)

        _check("env_id", isinstance(self.env_id, str) and bool(self.env_id), self.env_id, "an environment id or name")
        try:
            set_("env_id", env_id_of(self.env_id))
        except ValueError as error:
            raise ValueError(f"TrainConfig.env_id: {error}") from None
        _check("algo", isinstance(self.algo, str) and self.algo.lower() in ALGOS, self.algo, f"one of {ALGOS}")
        set_("algo", self.algo.lower())
        for name in ("timesteps", "n_envs"):
            value = getattr(self, name)
            _check(name, value is None or (_is_int(value) and value > 0), value, "a positive integer or None")
        _check("seed", _is_int(self.seed) and self.seed >= 0, self.seed, "a non-negative integer")
        for name in ("eval_freq", "checkpoint_freq"):
            value = getattr(self, name)
            _check(name, value is None or (_is_int(value) and value >= 0), value, "a non-negative integer or None")
        _check("eval_size", _is_int(self.eval_size) and self.eval_size > 0, self.eval_size, "a positive integer")
        suites = self.eval_suites
        if isinstance(suites, str):
            suites = suites.split(",")
        if suites is not None:
            suites = tuple(suites)
            _check("eval_suites", bool(suites) and all(isinstance(s, str) and s for s in suites), self.eval_suites,
                   "None or suite names")  # fmt: skip
        set_("eval_suites", suites)
        _check("select", self.select in SELECT, self.select, f"one of {SELECT}")
        _check("verbose", _is_int(self.verbose) and self.verbose >= 0, self.verbose, "a non-negative integer")
        threads = self.torch_threads
        _check("torch_threads", threads is None or (_is_int(threads) and threads >= 0), threads,
               "a non-negative integer or None")  # fmt: skip
        _check("device", isinstance(self.device, str) and bool(self.device), self.device, "a torch device name")
        for name in ("out", "tensorboard", "conf_file"):
            value = getattr(self, name)
            _check(name, value is None or isinstance(value, (str, Path)), value, "a path or None")
        _check("command", self.command is None or isinstance(self.command, str), self.command, "a string or None")
        for name in ("hyperparams", "env_kwargs", "residual"):
            value = getattr(self, name)
            _check(name, value is None or isinstance(value, Mapping), value, "a dict or None")
            if value is not None:
                set_(name, dict(value))
        if self.residual:  # as the trainer will build it (agents.residual.residual_spec)
            from agents.residual import residual_spec

            try:
                residual_spec(**self.residual)
            except (TypeError, ValueError) as error:
                raise ValueError(f"TrainConfig.residual {self.residual!r}: {error}") from None

    @property
    def env_name(self) -> str:
        """The registry's name of :attr:`env_id` (``"DropTest"``)."""
        return env_name(self.env_id)

    @property
    def out_dir(self) -> Path:
        """:attr:`out`, or ``runs/<Env>_<algo>_s<seed>``."""
        return Path(self.out or f"runs/{self.env_name}_{self.algo}_s{self.seed}")


def train(config: TrainConfig | str | None = None, /, *args, on_validation=None, **kwargs) -> dict:
    """Train as ``config`` says; returns the ``train.json`` record (also written to ``config.out_dir``).

    ``train(TrainConfig(...))``.  Without a config, the arguments are :class:`TrainConfig`'s fields, as this
    function's own parameters were (``train("gear_env/DropTest-v0", "ppo", timesteps=2048, ...)``); with one,
    keyword arguments replace its fields.  ``on_validation``, if given, is called after each validation (the
    final one included) with its history entry (``timesteps``, ``wall_s``, ``score``, ``suites``, ``targets``...)
    and ``best`` (whether it became the best): :mod:`agents.sweep` reports these to Ray Tune.
    """
    if isinstance(config, TrainConfig):
        if args:
            raise TypeError("train(config, ...): further fields by keyword only")
        config = replace(config, **kwargs) if kwargs else config
    else:
        config = TrainConfig(*(() if config is None else (config,)), *args, **kwargs)
    return _train(config, on_validation)


def checked_setup(config: TrainConfig) -> tuple[dict, Setup, Validation]:
    """``(raw, setup, validation)`` of a run: its YAML entry with the overrides, what :func:`prepare` makes of it
    and its :class:`Validation`, checked before anything trains (a sweep's plan checks every trial so, rather
    than fail in each trial on Ray).

    Raises:
        ValueError: a model keyword the algorithm's constructor does not take (a misspelt hyperparameter), an
            environment keyword the environment does not take, or a validation suite the benchmark does not have.
    """
    raw = load_hyperparams(config.env_id, config.algo, config.conf_file)
    raw.update(config.hyperparams or {})
    if config.residual is not None:
        raw["residual"] = dict(config.residual) or None
    setup = prepare(
        config.env_id, config.algo, raw, n_envs=config.n_envs, timesteps=config.timesteps, env_kwargs=config.env_kwargs
    )
    cls = algo_class(config.algo)
    parameters = inspect.signature(cls).parameters
    if not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values()):
        unknown = sorted(set(setup.model_kwargs) - set(parameters))
        if unknown:
            raise ValueError(f"hyperparameter(s) {unknown} are not arguments of {cls.__name__}")
    registry.spec(config.env_id).probe(**env_arguments(setup.env_kwargs)).close()
    eval_suites = None if config.eval_suites is None else list(config.eval_suites)
    validation = Validation(
        config.env_id, setup.env_kwargs, size=config.eval_size, suites=eval_suites, select=config.select
    )
    return raw, setup, validation


def _train(config: TrainConfig, on_validation=None) -> dict:
    import gymnasium
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    if config.torch_threads:
        torch.set_num_threads(int(config.torch_threads))
    env_id, algo, seed, conf_file = config.env_id, config.algo, config.seed, config.conf_file
    cls = algo_class(algo)
    raw, setup, validation = checked_setup(config)
    out = config.out_dir
    out.mkdir(parents=True, exist_ok=True)

    env = make_vec_env(env_id, setup.n_envs, setup.env_kwargs, residual=setup.residual, member_seeds=setup.member_seeds)
    if setup.normalize is not None:
        env = VecNormalize(env, **setup.normalize)
    vec_config = getattr(env.unwrapped.env, "config", None) if hasattr(env.unwrapped, "env") else None
    calibration = training_calibration(env_id, setup.env_kwargs, vec_config)

    tensorboard, progress = config.tensorboard, config.progress
    if tensorboard:
        try:
            import tensorboard as _tb  # noqa: F401
        except ImportError:
            warnings.warn("tensorboard is not installed; training without TensorBoard logs", stacklevel=3)
            tensorboard = None
    if progress:
        try:
            import rich  # noqa: F401
            import tqdm  # noqa: F401
        except ImportError:
            warnings.warn("the progress bar needs tqdm and rich; training without it", stacklevel=3)
            progress = False

    kwargs = dict(setup.model_kwargs)
    policy = kwargs.pop("policy", "MlpPolicy")
    tb_log = str(tensorboard) if tensorboard else None
    model = cls(policy, env, seed=seed, device=config.device, verbose=config.verbose, tensorboard_log=tb_log, **kwargs)
    if setup.residual and setup.residual.get("zero_init"):  # start from the base controller exactly
        from agents.residual import zero_correction

        zero_correction(model)

    meta = {
        "env_id": env_id,
        "env_name": env_name(env_id),
        "algo": algo,
        "seed": int(seed),
        "timesteps": int(setup.n_timesteps),
        "n_envs": setup.n_envs,
        "torch_threads": torch.get_num_threads(),
        "command": config.command or f"agents.train.train(env_id={env_id!r}, algo={algo!r}, seed={seed})",
        "conf_file": str(conf_file or hyperparams_file(algo)),
        "hyperparams": _clean(raw),
        "env_kwargs": _clean(setup.env_kwargs),
        "normalize": _clean(setup.normalize),
        "calibration": calibration,
        "residual": setup.residual,
        "member_seeds": setup.member_seeds,
        "versions": {
            "stable_baselines3": sb3.__version__,
            "torch": torch.__version__,
            "gymnasium": gymnasium.__version__,
            "python": sys.version.split()[0],
        },
    }
    meta["validation_set"] = validation.describe()
    meta["select"] = config.select
    eval_freq = max(setup.n_timesteps // 10, 1) if config.eval_freq is None else int(config.eval_freq)
    checkpoint_freq = max(setup.n_timesteps // 5, 1) if config.checkpoint_freq is None else int(config.checkpoint_freq)
    validator = _validation_callback_class()(
        validation, eval_freq, out / "best", meta, verbose=config.verbose, on_validation=on_validation
    )
    callbacks = [validator]
    if checkpoint_freq > 0:
        callbacks.append(
            CheckpointCallback(
                save_freq=max(checkpoint_freq // setup.n_envs, 1),
                save_path=str(out / "checkpoints"),
                name_prefix="model",
                save_vecnormalize=setup.normalize is not None,
            )
        )

    start = time.perf_counter()
    model.learn(setup.n_timesteps, callback=CallbackList(callbacks), progress_bar=progress, tb_log_name=algo)
    wall = time.perf_counter() - start
    validation_wall = sum(h["wall_s"] for h in validator.history)
    final = (
        validator.history[-1]
        if validator.history and validator.history[-1]["timesteps"] == model.num_timesteps
        else None
    )
    if final is None:
        final = validator.evaluate()

    model.save(out / "model.zip")
    files = [str(out / "model.zip")]
    if setup.normalize is not None:
        env.save(str(out / "vecnormalize.pkl"))
        files.append(str(out / "vecnormalize.pkl"))
    env.close()
    record = dict(
        meta,
        num_timesteps=int(model.num_timesteps),
        wall_time_s=wall,
        validation_wall_s=validation_wall,
        env_steps_per_s=model.num_timesteps / max(wall - validation_wall, 1e-9),
        validation={"final": final, "best": validator.best, "history": validator.history},
        files=files + [str(out / "train.json"), str(out / "best")],
    )
    (out / "train.json").write_text(json.dumps(_clean(record), indent=2) + "\n")
    return _clean(record)


#: What ``OUT/seeds.json`` of a multi-seed run (:func:`train_seeds`) is called.
SEEDS_FILE = "seeds.json"


def seed_dir(out, seed: int) -> Path:
    """The run directory of ``seed`` in a multi-seed run's directory ``out``: ``out/seed<k>``."""
    return Path(out) / f"seed{int(seed)}"


def train_seeds(config: TrainConfig, seeds, out=None, on_validation=None) -> list[dict]:
    """Train ``config`` once per seed of ``seeds``, one after the other, into ``out/seed<k>`` (:func:`seed_dir`).

    ``out`` defaults to ``config.out``, else ``runs/<Env>_<algo>``.  Each run is :func:`train` of ``config``
    with its seed and run directory (and, if ``config.tensorboard`` is set, ``<tensorboard>/seed<k>``), its
    ``train.json`` recording the equivalent single-seed command (:func:`agents.sweep.train_command`).  Writes
    ``out/seeds.json`` (:data:`SEEDS_FILE`: the seeds and their run directories, relative to ``out``) after
    each run; returns the ``train.json`` records in seed order.  ``agents.sweep`` runs them in parallel.
    """
    from agents.sweep import train_command

    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds) or any(s < 0 for s in seeds):
        raise ValueError(f"seeds must be distinct non-negative integers, got {seeds!r}")
    out = Path(out or config.out or f"runs/{config.env_name}_{config.algo}")
    listing = {"env_id": config.env_id, "algo": config.algo, "seeds": seeds, "runs": {}}
    records = []
    for seed in seeds:
        run = replace(config, seed=seed, out=seed_dir(out, seed))
        if config.tensorboard:
            run = replace(run, tensorboard=Path(config.tensorboard) / f"seed{seed}")
        run = replace(run, command=train_command(run))
        records.append(train(run, on_validation=on_validation))
        listing["runs"][str(seed)] = seed_dir(".", seed).as_posix()
        out.mkdir(parents=True, exist_ok=True)
        (out / SEEDS_FILE).write_text(json.dumps(listing, indent=2) + "\n")
    return records


def parser() -> argparse.ArgumentParser:
    """The command line of ``python -m agents.train`` (``gear-env-train``)."""
    from agents.sweep import parse_seeds

    parser = argparse.ArgumentParser(prog="gear-env-train", description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="gear_env/DropTest-v0", help="environment id or name (DropTest)")
    parser.add_argument("--algo", default="ppo", choices=ALGOS)
    parser.add_argument("--timesteps", type=int, help="environment steps (default: the YAML's n_timesteps)")
    seeding = parser.add_mutually_exclusive_group()
    seeding.add_argument("--seed", type=int, default=0)
    seeding.add_argument("--seeds", type=parse_seeds, help="train once per seed, in turn, into OUT/seed<k>: 0-4, "
                         "0,2,5 or 0-2,7 (python -m agents.sweep runs them in parallel)")  # fmt: skip
    parser.add_argument("--n-envs", type=int, help="vector env members (default: the YAML's n_envs)")
    parser.add_argument("--out", help="output directory (default runs/<Env>_<algo>_s<seed>; runs/<Env>_<algo> "
                        "with --seeds)")  # fmt: skip
    parser.add_argument("--tensorboard", nargs="?", const="", help="TensorBoard logs (default directory OUT/tb)")
    parser.add_argument("--conf-file", help="rl-zoo3-format YAML (default agents/hyperparams/<algo>.yml)")
    parser.add_argument("--hyperparams", nargs="+", default=(), metavar="KEY:VALUE", help="override YAML keys")
    parser.add_argument("--env-kwargs", nargs="+", metavar="KEY:VALUE", help="replace the YAML's env_kwargs")
    parser.add_argument("--eval-freq", type=int, help="validate every N env steps (default timesteps/10; 0: at end)")
    parser.add_argument("--eval-size", type=int, default=64, help="Monte-Carlo validation members (default 64)")
    parser.add_argument("--eval-suites", help="comma-separated benchmark suites to validate on (default all)")
    parser.add_argument("--select", default="targets", choices=SELECT,
                        help="best/ by targets met then return (default), or by return")  # fmt: skip
    parser.add_argument("--checkpoint-freq", type=int, help="checkpoint every N env steps (default timesteps/5)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--verbose", type=int, default=1)
    parser.add_argument("--residual", metavar="BASE", help="residual RL on this classical controller (force_tracking)")
    parser.add_argument("--residual-scale", type=float, help=f"bound of the correction (default {RESIDUAL_SCALE} with "
                        "--residual); without --residual, replaces the scale of the YAML's residual")  # fmt: skip
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads (default 1; 0: torch's)")
    return parser


def config_from_args(args: argparse.Namespace, command: str | None = None) -> TrainConfig:
    """The :class:`TrainConfig` of parsed :func:`parser` arguments (``command``: the command line to record)."""
    config = TrainConfig(
        args.env,
        args.algo,
        timesteps=args.timesteps,
        seed=args.seed,
        n_envs=args.n_envs,
        out=args.out,
        conf_file=args.conf_file,
        hyperparams=parse_pairs(args.hyperparams),
        env_kwargs=None if args.env_kwargs is None else parse_pairs(args.env_kwargs),
        eval_freq=args.eval_freq,
        eval_size=args.eval_size,
        eval_suites=args.eval_suites.split(",") if args.eval_suites else None,
        select=args.select,
        checkpoint_freq=args.checkpoint_freq,
        progress=not args.no_progress,
        verbose=args.verbose,
        device=args.device,
        torch_threads=args.torch_threads or None,
        command=command,
        residual=residual_from_args(args),
    )
    out = args.out or str(config.out_dir)
    tensorboard = None if args.tensorboard is None else (args.tensorboard or str(Path(out) / "tb"))
    return replace(config, out=out, tensorboard=tensorboard)


def residual_from_args(args: argparse.Namespace) -> dict | None:
    """:attr:`TrainConfig.residual` of ``--residual`` and ``--residual-scale``: ``None`` (the YAML's) without either.

    ``--residual BASE`` is ``{"base": BASE, "scale": --residual-scale or RESIDUAL_SCALE}``; ``--residual-scale``
    alone is the residual the YAML (with ``--hyperparams``) configures, with that scale.

    Raises:
        ValueError: ``--residual-scale`` without ``--residual`` for a configuration with no residual.
    """
    if args.residual is not None:
        return {"base": args.residual, "scale": RESIDUAL_SCALE if args.residual_scale is None else args.residual_scale}
    if args.residual_scale is None:
        return None
    env_id = env_id_of(args.env)
    raw = load_hyperparams(env_id, args.algo, args.conf_file)
    raw.update(parse_pairs(args.hyperparams))
    residual = residual_entry(raw.get("residual"))
    if not residual:
        conf = args.conf_file or hyperparams_file(args.algo)
        raise ValueError(
            f"--residual-scale {args.residual_scale}: {conf} gives {env_id} no residual to scale; pass --residual BASE"
        )
    return dict(residual, scale=args.residual_scale)


def main(argv=None) -> int:
    cli = parser()
    args = cli.parse_args(argv)
    command = shlex.join(["python", "-m", "agents.train", *(sys.argv[1:] if argv is None else argv)])
    # A value the configuration refuses (a negative count, an unknown environment, a malformed key:value pair) is
    # a usage error with its message, not a traceback. What is refused later, in training (a suite name the
    # benchmark does not have), is not caught here.
    try:
        config = _seeds_config(args) if args.seeds is not None else config_from_args(args, command)
    except ValueError as error:
        cli.error(str(error))
    if args.seeds is not None:
        return _main_seeds(config, args.seeds)
    out = config.out  # printed as given (or the default's string)
    record = train(config)
    final = record["validation"]["final"]
    print(f"\ntrained {record['algo']} on {record['env_id']}: {record['num_timesteps']:,} steps in "
          f"{record['wall_time_s']:.1f} s ({record['env_steps_per_s']:,.0f} env-steps/s)")  # fmt: skip
    print(f"final validation: {headline(final)}")
    best = record["validation"]["best"]
    if best is not None:
        print(f"best validation (@ {best['timesteps']:,} steps, {out}/best): {headline(best)}")
    print(f"wrote {out}/model.zip, train.json" + (", vecnormalize.pkl" if record["normalize"] is not None else ""))
    return 0


def _seeds_config(args: argparse.Namespace) -> TrainConfig:
    """``--seeds``: the configuration of the first seed, writing under the run directory of them all."""
    args = argparse.Namespace(**vars(args))
    out = args.out or f"runs/{env_name(env_id_of(args.env))}_{args.algo}"
    tensorboard = None if args.tensorboard is None else (args.tensorboard or str(Path(out) / "tb"))
    args.seed, args.out, args.tensorboard = args.seeds[0], out, None
    return replace(config_from_args(args), tensorboard=tensorboard)


def _main_seeds(config: TrainConfig, seeds) -> int:
    """``--seeds``: one :func:`train` per seed (:func:`train_seeds`), then one line per seed."""
    out = config.out
    records = train_seeds(config, seeds)
    print(f"\ntrained {config.algo} on {config.env_id} over seeds {seeds}:")
    for record in records:
        print(f"seed {record['seed']} ({record['wall_time_s']:.1f} s): {headline(record['validation']['final'])}")
    print(f"wrote {out}/seed<k>/ and {out}/{SEEDS_FILE}; statistics: python -m agents.evaluate --sweep {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
