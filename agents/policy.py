"""Trained policies: loading them with their normalization, and offering them to the benchmark."""

import json
import pickle
import re
from pathlib import Path

import numpy as np

from agents.export import POLICY_FILE

#: Where shipped policies live: ``agents/policies/<Env>_<algo>/``.
POLICY_DIR = Path(__file__).parent / "policies"
#: The algorithms :mod:`agents.train` knows, by their rl-zoo3 names.
ALGOS = ("ppo", "sac", "td3")

__all__ = [
    "ALGOS",
    "POLICY_DIR",
    "AgentPolicy",
    "canonical_env_id",
    "check_env_id",
    "env_name",
    "load",
    "policy_seeds",
    "register_agents",
    "shipped_agents",
    "shipped_policies",
]


def env_name(env_id: str) -> str:
    """The benchmark's name of an environment id: ``"gear_env/DropTest-v0"`` → ``"DropTest"``.

    Read from :data:`gear_env.registry.ENVS`; a name stays itself and Gymnasium's ``"module:id"`` form is
    accepted.  An id the registry does not know (e.g. another package's, in an rl-zoo3 run) gives its last
    part without the version (``""`` gives ``""``).
    """
    from gear_env.registry import spec

    key = env_id.rpartition(":")[2]
    try:
        return spec(key).name
    except ValueError:
        return key.split("/")[-1].rsplit("-v", 1)[0]


def canonical_env_id(env: str) -> str:
    """``env`` as the registered id it stands for: a name gives its ``-v0`` (``"DropTest"`` →
    ``"gear_env/DropTest-v0"``), Gymnasium's ``"module:id"`` form its id; an id the registry does not know (another
    package's) stays itself."""
    from gear_env.registry import spec

    key = env.rpartition(":")[2]
    try:
        return spec(key).id
    except ValueError:
        return key


def check_env_id(where, recorded: str | None, requested: str | None) -> None:
    """Refuse a policy trained on ``recorded`` (its ``train.json``'s ``env_id``) where ``requested`` is asked for.

    Policy directories are named by the environment's name, not its version (``agents/policies/DropTest_sac`` is
    ``gear_env/DropTest-v0``'s), so a policy found by name may be another version's: that is an error, not a
    silent substitute.  Nothing is checked when either is unknown (``None`` or empty).

    Raises:
        ValueError: the two name different registered ids.
    """
    if recorded and requested and canonical_env_id(recorded) != canonical_env_id(requested):
        raise ValueError(
            f"{where}: the policy was trained on {recorded!r}, not on the requested env_id={requested!r} "
            "(policy directories are not versioned: load another version's policy by its path)"
        )


def env_id_of(name: str) -> str:
    """The registered id of a registry name (``"DropTest"`` → ``"gear_env/DropTest-v0"``); an id stays itself.

    Raises:
        ValueError: ``name`` is neither an id nor a name of :data:`gear_env.registry.ENVS`.
    """
    from gear_env.registry import spec

    return name if "/" in name else spec(name).id


def algo_class(algo: str):
    """The Stable-Baselines3 class of ``algo`` (``"ppo"``, ``"sac"``, ``"td3"``)."""
    import stable_baselines3 as sb3

    classes = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}
    try:
        return classes[algo.lower()]
    except KeyError:
        raise ValueError(f"unknown algorithm {algo!r}; known: {', '.join(classes)}") from None


def jsonable(value):
    """Calibration dicts (NumPy scalars and arrays inside) as plain JSON values."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def observation_adapter(env: str, trained: dict | None, actual: dict | None):
    """``obs → obs`` mapping observations calibrated as ``actual`` onto the calibration the policy was trained with.

    The environments scale sensors by constants fixed per environment (e.g. DropTest's stroke
    rate by ``v₀``, the top of the sink-rate range): a policy trained on the Monte-Carlo spread
    sees ``rate/v₀(3.66 m/s)`` where the benchmark's nominal suite gives ``rate/v₀(3.05 m/s)``.
    With both calibrations' ``scales`` dicts and the environment module's ``OBSERVATION`` names,
    entry ``k`` is multiplied by ``actual[key] / trained[key]`` (``key`` the entry's name, or
    ``"force"`` for the ``*_force`` entries) and clipped to the observation bounds.  ``None``
    when nothing changes.
    """
    if not trained or not actual:
        return None
    a, t = actual.get("scales"), trained.get("scales")
    if not isinstance(a, dict) or not isinstance(t, dict):
        return None
    names = _observation_names(env)
    if names is None:
        return None
    factor = np.ones(len(names))
    for k, name in enumerate(names):
        key = name if name in t else ("force" if name.endswith("force") and "force" in t else None)
        if key is not None and key in a and float(t[key]) != 0.0:
            factor[k] = float(a[key]) / float(t[key])
    if np.allclose(factor, 1.0, rtol=1e-12, atol=0.0):
        return None
    low, high = _observation_bounds(env)
    width = len(names)

    def adapt(obs):
        # A later version appends channels (DropTest-v1's wheel speed): those pass unchanged.
        out = np.array(obs, dtype=np.float64)
        head = out[..., :width] * factor
        out[..., :width] = np.clip(head, low, high) if low is not None else head
        return out

    adapt.factor = factor
    return adapt


def _default_scales(env_id: str, config) -> dict | None:
    """The environment's observation scales of ``config`` (the classical controllers' default), or ``None`` for
    an id the registry does not know."""
    from gear_env.registry import spec

    try:
        version = spec(env_id)
    except ValueError:
        return None
    return version.observation_scales(config)


def _env_module(env: str):
    """The environment's module (``gear_env.envs.<module>``, :attr:`gear_env.registry.EnvSpec.module`), or ``None``."""
    from gear_env.registry import ENVS

    entry = ENVS.get(env_name(env))
    return None if entry is None else entry.env_module()


def _observation_names(env: str):
    module = _env_module(env)
    return None if module is None else getattr(module, "OBSERVATION", None)


def _observation_bounds(env: str):
    module = _env_module(env)
    if module is None or not hasattr(module, "OBS_LOW"):
        return None, None
    return np.asarray(module.OBS_LOW, dtype=np.float64), np.asarray(module.OBS_HIGH, dtype=np.float64)


class AgentPolicy:
    """A trained SB3 model with its observation normalization: acts on raw environment observations (a residual
    policy through its :meth:`controller`).

    Attributes:
        model: the Stable-Baselines3 model, or its policy alone for an exported ``policy.pt``
            (:mod:`agents.export`); both ``predict`` alike.
        algo, env_id: the algorithm and the environment id it was trained on.
        meta: the run's ``train.json`` (empty if there was none).
        calibration: the training environment's observation calibration (``meta["calibration"]``).
        obs_mean, obs_var, epsilon, clip_obs: ``VecNormalize``'s observation statistics
            (``None`` mean: no normalization).
        folder: the directory it was loaded from (:func:`load`), where its training seeds are
            (:func:`policy_seeds`); ``None`` for a model in memory.
    """

    def __init__(
        self, model, algo: str, env_id: str, obs_rms=None, epsilon=1e-8, clip_obs=10.0, meta=None, folder=None
    ):
        self.model = model
        self.algo = algo
        self.env_id = env_id
        self.folder = None if folder is None else Path(folder)
        self.meta = dict(meta or {})
        self.calibration = self.meta.get("calibration")
        self.obs_mean = None if obs_rms is None else np.array(obs_rms.mean, dtype=np.float64)
        self.obs_var = None if obs_rms is None else np.array(obs_rms.var, dtype=np.float64)
        self.epsilon = float(epsilon)
        self.clip_obs = float(clip_obs)
        self.observation_space = model.observation_space
        self.action_space = model.action_space

    @classmethod
    def from_training(cls, model, vec_normalize, algo, env_id, meta=None):
        """Wrap an in-memory model and its (current) ``VecNormalize`` (or ``None``)."""
        if vec_normalize is not None and vec_normalize.norm_obs:
            return cls(model, algo, env_id, vec_normalize.obs_rms, vec_normalize.epsilon, vec_normalize.clip_obs, meta)
        return cls(model, algo, env_id, meta=meta)

    @property
    def env_name(self) -> str:
        return env_name(self.env_id)

    @property
    def residual(self) -> dict | None:
        """``{"base", "scale", "base_kwargs"}`` of a residual policy (``train.json``), else ``None``.

        A residual policy's network outputs the *correction* in ``[-1, 1]`` (:meth:`correction`), and :meth:`predict`
        refuses it; :meth:`controller` returns the full law, ``clip(base(obs) + scale · correction, -1, 1)``
        (:mod:`agents.residual`), which acts on raw observations.
        """
        return self.meta.get("residual") or None

    def normalize_obs(self, obs) -> np.ndarray:
        """``VecNormalize.normalize_obs`` with the saved statistics (identity without normalization)."""
        obs = np.asarray(obs, dtype=np.float32)
        if self.obs_mean is None:
            return obs
        out = np.clip((obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon), -self.clip_obs, self.clip_obs)
        return out.astype(np.float32)

    def predict(self, obs, deterministic: bool = True):
        """``(actions, None)`` as SB3's ``predict``, for raw observations ``(obs_dim,)`` or ``(N, obs_dim)``.

        Raises:
            ValueError: a residual policy (:attr:`residual`), whose actions need its base controller: act with
                :meth:`controller` instead.
        """
        if self.residual is not None:
            # Its output acts through a stateful controller (a correction to its action, or one of its gains), and
            # with features it reads that controller's estimates too: a raw observation alone gives no action.
            raise ValueError(self._residual_predict_error())
        return self._predict(obs, deterministic)

    def correction(self, seen, deterministic: bool = True) -> np.ndarray:
        """A residual policy's network output on its own observation ``seen`` (``(N, k)``: the raw observation,
        adapted, and/or its base's features, as :class:`agents.residual.ResidualController` builds it): the
        correction in ``[-1, 1]``, or the knob's setting."""
        return self._predict(seen, deterministic)[0]

    def _predict(self, obs, deterministic):
        action, state = self.model.predict(self.normalize_obs(obs), deterministic=deterministic)
        return action, state

    def _residual_predict_error(self) -> str:
        base, knob = self.residual.get("base"), self.residual.get("knob")
        output = f"the base's gain {knob['name']!r}" if knob else "a correction to the base's action"
        shown = {
            "the raw observation": self.residual.get("raw", True),
            "the base's features": self.residual.get("features"),
        }
        seen = " and ".join(name for name, on in shown.items() if on)
        width = int(np.prod(self.observation_space.shape))
        return (
            f"{self._label()} is a residual policy on the base controller {base!r}: its network outputs {output} and "
            f"observes {width} values ({seen}), so predict(obs) gives no action; act on raw observations with "
            "policy.controller(config).act(obs), which builds the base and combines it with the network's output "
            "(policy.correction(seen) is that output, on the network's own observation)"
        )

    def _label(self) -> str:
        """The policy as a message names it: its directory, else its algorithm and environment."""
        return self.folder.name if self.folder is not None else f"{self.algo} policy of {self.env_id}"

    def __call__(self, obs) -> np.ndarray:
        """Deterministic actions only."""
        return self.predict(obs, deterministic=True)[0]

    def controller(self, config, name: str | None = None, **calibration):
        """A :class:`baselines.controller.PolicyController` for an environment calibrated as ``calibration``.

        ``calibration`` is what the benchmark passes its controller factories (``scales=...``); without
        ``scales`` (or with ``scales=None``) it is the environment's
        :meth:`gear_env.registry.EnvSpec.observation_scales` of ``config``, as the classical controllers
        default theirs and as the benchmark passes it on a suite of ``config`` without ranges (DropTest's
        Monte-Carlo suites are calibrated over their sink-rate range: pass theirs).  ``config=None`` (the
        training environment itself, :mod:`agents.train`'s validation without benchmark suites) keeps the
        training calibration.  Observations are mapped onto the training calibration first
        (:func:`observation_adapter`).  For a residual policy (:attr:`residual`), a
        :class:`agents.residual.ResidualController`: the base controller designed on ``config`` and
        ``calibration`` (raw observations) plus ``scale ×`` the policy's correction.
        """
        from baselines.controller import AGENT_PREFIX, PolicyController

        if config is not None and calibration.get("scales") is None:
            scales = _default_scales(self.env_id, config)
            if scales is not None:  # without it the adapter would leave the training calibration in place
                calibration["scales"] = scales
        adapt = observation_adapter(self.env_name, self.calibration, calibration)

        def policy(obs):
            return self(adapt(obs) if adapt is not None else obs)

        if self.residual is not None:  # base controller + scale x the policy's correction
            from agents.residual import ResidualController, make_base, num_features
            from gear_env.registry import spec

            base = make_base(self.env_id, self.residual, config, **calibration)
            features = bool(self.residual.get("features"))
            raw = self.residual.get("raw", True)
            observed = int(np.prod(self.observation_space.shape))
            # The raw part is the training env's whole observation, which may extend the base's (a -v1 env).
            raw_dim = spec(self.env_id).observation_size if raw else 0
            expected = raw_dim + (num_features(base) if features else 0)
            if observed != expected:  # e.g. trained when the base had fewer features
                raise ValueError(
                    f"policy observes {observed} values, but {base.name} with features={features}, raw={raw} "
                    f"gives {expected}: trained against another version of the base"
                )
            raw_dim = raw_dim or base.obs_dim
            return ResidualController(base, self.correction, self.residual["scale"], name or AGENT_PREFIX + self.algo,
                                      adapt=adapt, features=features, gate=self.residual.get("gate"),
                                      knob=self.residual.get("knob"), raw=raw, obs_dim=raw_dim)  # fmt: skip
        return PolicyController(
            config,
            policy,
            name or AGENT_PREFIX + self.algo,
            self.env_name,
            obs_dim=int(np.prod(self.observation_space.shape)),
            act_dim=int(np.prod(self.action_space.shape)),
        )

    def __repr__(self):
        return f"AgentPolicy(algo={self.algo!r}, env_id={self.env_id!r}, normalized={self.obs_mean is not None})"


# Loading ---------------------------------------------------------------------------------------------------


def _model_file(folder: Path) -> Path | None:
    """The policy file of a directory: an exported ``policy.pt`` (:mod:`agents.export`), else ``model.zip``."""
    return next((folder / name for name in (POLICY_FILE, "model.zip") if (folder / name).exists()), None)


#: The model file of an SB3 ``CheckpointCallback``: ``<prefix>_<N>_steps.zip``.
_CHECKPOINT = re.compile(r"(?P<prefix>.+)_(?P<steps>\d+)_steps")


def _statistics_file(model: Path) -> Path | None:
    """The ``VecNormalize`` statistics saved with ``model``, or ``None``.

    A checkpoint ``<prefix>_<N>_steps.zip`` has its own, ``<prefix>_vecnormalize_<N>_steps.pkl`` (as SB3's
    ``CheckpointCallback`` with ``save_vecnormalize`` names them): the run's final statistics would not match
    it.  Any other model has ``vecnormalize.pkl`` or ``<stem>_vecnormalize.pkl`` beside it.
    """
    folder = model.parent
    checkpoint = _CHECKPOINT.fullmatch(model.stem)
    if checkpoint is not None:
        candidates = [folder / f"{checkpoint['prefix']}_vecnormalize_{checkpoint['steps']}_steps.pkl"]
    else:
        candidates = [folder / "vecnormalize.pkl", folder / f"{model.stem}_vecnormalize.pkl"]
    return next((c for c in candidates if c.exists()), None)


def _resolve(path_or_name, env_id=None) -> tuple[Path, Path | None, Path | None, dict]:
    """``(policy.pt or model.zip, vecnormalize.pkl or None, metadata file or None, metadata)`` of a path or a
    shipped name."""
    path = Path(path_or_name)
    if not path.exists():
        candidates = [POLICY_DIR / str(path_or_name)]
        if env_id is not None:
            candidates.insert(0, POLICY_DIR / f"{env_name(env_id)}_{path_or_name}")
        found = next((c for c in candidates if _model_file(c) is not None), None)
        if found is None:
            shipped = ", ".join(sorted(p.name for p in shipped_policies())) or "none"
            raise FileNotFoundError(f"no policy at {path_or_name!r} (shipped policies: {shipped})")
        path = found
    if path.is_dir():
        model = _model_file(path)
        if model is None:
            zips = sorted(path.glob("*.zip"))  # an rl-zoo3 run folder: <env>.zip (and best_model.zip)
            zips = [z for z in zips if z.name != "best_model.zip"] or zips
            if not zips:
                raise FileNotFoundError(f"no model.zip (or other .zip) in {path}")
            model = zips[0]
    else:
        model = path
    folder = model.parent
    meta, meta_path = {}, None
    for candidate in (folder / "train.json", folder.parent / "train.json"):
        if candidate.exists():
            meta_path, meta = candidate, json.loads(candidate.read_text())
            break
    stats = _statistics_file(model)
    zoo = folder / model.stem.replace("best_model", "").strip("_")
    if not meta:  # rl-zoo3 layout: <run>/<env>.zip, <run>/<env>/{args.yml,config.yml,vecnormalize.pkl}
        subs = [zoo] if zoo.is_dir() else [d for d in folder.iterdir() if d.is_dir() and (d / "args.yml").exists()]
        for sub in subs:
            if (sub / "args.yml").exists():
                import yaml

                args = dict(yaml.unsafe_load((sub / "args.yml").read_text()))
                meta = {"algo": args.get("algo"), "env_id": args.get("env"), "env_kwargs": args.get("env_kwargs")}
                meta_path = sub / "args.yml"
                if stats is None and (sub / "vecnormalize.pkl").exists():
                    stats = sub / "vecnormalize.pkl"
                break
    return model, stats, meta_path, meta


def _check_statistics(model_path: Path, stats_path: Path | None, meta: dict) -> None:
    """Refuse a model whose run normalized its observations (``train.json``'s ``normalize``) but whose
    statistics file is missing: it would act on raw observations it never saw in training.

    Raises:
        FileNotFoundError: no statistics file for a normalized run.
    """
    normalize = meta.get("normalize")
    if stats_path is None and isinstance(normalize, dict) and normalize.get("norm_obs", True):
        raise FileNotFoundError(
            f"{model_path}: train.json says normalize={normalize}, but there is no VecNormalize statistics file "
            "for it (vecnormalize.pkl, or <prefix>_vecnormalize_<N>_steps.pkl beside a checkpoint)"
        )


def load(path_or_name, env_id: str | None = None) -> AgentPolicy:
    """Load a trained agent: a run or policy directory, a ``.zip``, or a shipped policy's name.

    Args:
        path_or_name: a directory with ``policy.pt`` or ``model.zip`` (+ ``vecnormalize.pkl``,
            ``train.json``), a model ``.zip`` or ``policy.pt``, an rl-zoo3 run folder, or the name of a shipped policy
            (``"DropTest_ppo"``, or ``"ppo"`` with ``env_id``).
        env_id: the environment id, when the metadata does not say (or to pick a shipped policy).

    Returns:
        An :class:`AgentPolicy`; ``policy.predict(raw_obs)`` → ``(actions, None)``, or for a residual policy
        (the shipped ones are) ``policy.controller(config).act(raw_obs)``.

    Raises:
        ValueError: the policy's ``train.json`` names another environment than ``env_id`` (:func:`check_env_id`).
        FileNotFoundError: no policy there, or a normalized run's statistics are missing.
    """
    model_path, stats_path, _, meta = _resolve(path_or_name, env_id)
    check_env_id(model_path.parent, meta.get("env_id"), env_id)
    _check_statistics(model_path, stats_path, meta)
    algo = meta.get("algo")
    env = meta.get("env_id") or env_id
    if env is None:
        raise ValueError(f"{model_path}: no train.json saying the environment; pass env_id")
    if model_path.suffix == ".pt":  # an exported policy: the acting part alone
        from agents.export import load_policy

        if algo is None:
            raise ValueError(f"{model_path}: no train.json saying the algorithm")
        model = load_policy(model_path)
    elif algo is None:  # try each: SB3 refuses a zip of another algorithm's policy class
        for candidate in ALGOS:
            try:
                model = algo_class(candidate).load(model_path, device="cpu")
                algo = candidate
                break
            except (ValueError, KeyError, TypeError, AssertionError, RuntimeError):
                continue
        else:
            raise ValueError(f"{model_path}: not a PPO, SAC or TD3 model")
    else:
        model = algo_class(algo).load(model_path, device="cpu")
    obs_rms, epsilon, clip_obs = None, 1e-8, 10.0
    if stats_path is not None:
        with open(stats_path, "rb") as handle:
            vec_normalize = pickle.load(handle)
        if getattr(vec_normalize, "norm_obs", False):
            obs_rms, epsilon, clip_obs = vec_normalize.obs_rms, vec_normalize.epsilon, vec_normalize.clip_obs
    meta = dict(meta, algo=algo, env_id=env)
    return AgentPolicy(model, algo, env, obs_rms, epsilon, clip_obs, meta, folder=model_path.parent)


#: A policy directory's training seeds: ``seeds.json`` (``{"runs": {seed: directory relative to the policy's}}``,
#: as ``agents.train --seeds`` writes it), else the policy directories ``seeds/seed<k>/``.
SEEDS_FILE = "seeds.json"
SEEDS_DIR = "seeds"


def policy_seeds(folder) -> dict[int, Path]:
    """``{seed: policy directory}`` of the training seeds a policy directory holds (``{}`` for none).

    ``folder/seeds.json`` lists them (:data:`SEEDS_FILE`), or ``folder/seeds/seed<k>/`` hold them, each a policy
    directory (``policy.pt`` or ``model.zip``, ``vecnormalize.pkl``, ``train.json``); a run directory listed
    stands for its ``best/`` where it has one.

    Raises:
        FileNotFoundError: a seed listed in ``seeds.json`` has no policy file.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return {}
    listing = folder / SEEDS_FILE
    if listing.exists():
        runs = {int(k): folder / v for k, v in json.loads(listing.read_text())["runs"].items()}
        runs = {k: (v / "best" if _model_file(v / "best") is not None else v) for k, v in runs.items()}
        missing = [str(v) for v in runs.values() if _model_file(v) is None]
        if missing:
            raise FileNotFoundError(f"{listing}: no policy.pt or model.zip in {', '.join(missing)}")
        return dict(sorted(runs.items()))
    found = {}
    for sub in (folder / SEEDS_DIR).glob("seed*"):
        if sub.name[4:].isdigit() and _model_file(sub) is not None:
            found[int(sub.name[4:])] = sub
    return dict(sorted(found.items()))


def shipped_agents() -> list[tuple[str, Path]]:
    """``(label, directory)`` of every shipped policy (:func:`shipped_policies`), the label and source
    :func:`register_agents` gives them: the algorithm, then ``<algo>-2``, ... for another policy of the same
    algorithm and environment name (a ``-v1`` policy shipped with ``--dest`` beside the ``-v0`` one), as
    :func:`register_agents` labels the sources it is given, rather than one replacing the other.

    Raises:
        ValueError: a directory ``<Env>_<algo>`` whose policy is not of the id ``<Env>`` names (its ``-v0``,
            :func:`env_id_of`): what ``load(algo, env_id=...)`` and ``agents.ship`` take the name to mean.
    """
    from gear_env.registry import ENVS

    found, counts = [], {}
    # The default folders (<Env>_<algo>, the -v0 policies) first: theirs are the plain labels the results name.
    for folder in sorted(shipped_policies(), key=lambda folder: folder.name.rpartition("_")[0] not in ENVS):
        env, _, algo = folder.name.rpartition("_")
        recorded = _resolve(folder)[3].get("env_id")
        requested = env_id_of(env) if env in ENVS else None  # another name (an explicit --dest) says nothing
        check_env_id(folder, recorded, requested)
        key = (algo, env_name(recorded or env))
        counts[key] = counts.get(key, 0) + 1
        found.append((algo if counts[key] == 1 else f"{algo}-{counts[key]}", folder))
    return found


def shipped_policies() -> list[Path]:
    """The policy directories shipped in ``agents/policies/`` (each with a ``policy.pt`` or ``model.zip``)."""
    if not POLICY_DIR.is_dir():
        return []
    return sorted(p for p in POLICY_DIR.iterdir() if p.is_dir() and _model_file(p) is not None)


# The benchmark --------------------------------------------------------------------------------------------

#: ``{label: {env name: policy source}}`` behind the loaders :func:`register_agents` installed.
_REGISTERED: dict[str, dict[str, object]] = {}


def _same(a, b) -> bool:
    if isinstance(a, AgentPolicy) or isinstance(b, AgentPolicy):
        return a is b
    return str(a) == str(b)


def _loader(label: str):
    def loader(env: str, config, **calibration):
        sources = _REGISTERED.get(label, {})
        if env not in sources:
            have = ", ".join(sources) or "none"
            raise KeyError(f"agent:{label} has no policy for {env!r} (has: {have})")
        source = sources[env]
        policy = source if isinstance(source, AgentPolicy) else load(source)
        sources[env] = policy  # load once per process
        from baselines.controller import AGENT_PREFIX

        return policy.controller(config, name=AGENT_PREFIX + label, **calibration)

    loader.label = label
    return loader


def _seed_loader(label: str, seed: int, folder: Path):
    """The loader of one training seed of ``agent:<label>`` (``agent:<label>/seed<k>``), loading it once."""
    cache = {}

    def loader(env: str, config, **calibration):
        if "policy" not in cache:
            cache["policy"] = load(folder)
        policy = cache["policy"]
        if policy.env_name != env:
            raise KeyError(f"agent:{label} seed {seed} has no policy for {env!r} (has: {policy.env_name})")
        from baselines.controller import AGENT_PREFIX

        return policy.controller(config, name=f"{AGENT_PREFIX}{label}/seed{seed}", **calibration)

    loader.label, loader.seed, loader.path = label, int(seed), folder
    return loader


def register_agents(agents=None) -> list[str]:
    """Make trained agents resolvable as ``agent:<label>`` controllers of the benchmark.

    Args:
        agents: ``None`` for every shipped policy (``agents/policies/<Env>_<algo>/``, label
            ``<algo>``, :func:`shipped_agents`), or an iterable of sources: paths, shipped names, loaded
            :class:`AgentPolicy` objects (with the seeds of the directory they were loaded from), or
            ``(label, source)`` pairs.  A source's label defaults to its algorithm (``ppo``, then
            ``ppo-2``, ... for more of the same algorithm and env).

    Returns:
        The controller names registered (``["agent:ppo", ...]``).  Each loader carries ``env_names``
        (the environments it has a policy for) and loads its policies lazily, once.  A policy directory
        that holds its training seeds (:func:`policy_seeds`) gives its loader ``seed_factories`` too: one
        loader per seed, in seed order, of the same signature (the benchmark runs every seed and puts the
        statistics over them on the agent's row).
    """
    from baselines.controller import AGENT_PREFIX, register_agent

    if agents is None:
        agents = shipped_agents()
    names = []
    for item in agents:
        label, source = item if isinstance(item, tuple) else (None, item)
        if isinstance(source, AgentPolicy):
            env = source.env_name
        else:
            _, _, _, meta = _resolve(source)
            env = env_name(meta.get("env_id") or "")
            if not env:
                source = load(source)
                env = source.env_name
        if label is None:
            algo = source.algo if isinstance(source, AgentPolicy) else _resolve(source)[3].get("algo", "agent")
            label, k = algo, 1
            while env in _REGISTERED.get(label, {}) and not _same(_REGISTERED[label][env], source):
                k += 1
                label = f"{algo}-{k}"
        _REGISTERED.setdefault(label, {})[env] = source
        loader = _loader(label)
        loader.env_names = set(_REGISTERED[label])
        folder = source.folder if isinstance(source, AgentPolicy) else _resolve(source)[0].parent
        seeds = policy_seeds(folder) if folder is not None else {}
        if seeds:
            loader.seed_factories = [_seed_loader(label, seed, path) for seed, path in seeds.items()]
        register_agent(label, loader)
        names.append(AGENT_PREFIX + label)
    return list(dict.fromkeys(names))
