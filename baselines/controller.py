"""One controller interface for every environment of the package, and the registry of controllers.

A controller is what a designer builds from the environment's **nominal**
configuration (the config the environment is constructed with; never the
randomized plant it is later tested on) and the sensor calibration of the
observation.  It maps observations to actions, for one environment
(``obs.shape == (obs_dim,)`` → ``(act_dim,)``) or a whole vector batch
(``(N, obs_dim)`` → ``(N, act_dim)``) in one call, and keeps per-environment
state (integrators, filters, estimators) that :meth:`Controller.reset` clears.

Subclasses implement :meth:`Controller._act`, always batched (``(N, obs_dim)``
float64 in, ``(N, act_dim)`` out), and :meth:`Controller._reset_state` for
their state arrays; the base class handles shapes and sizing, so that single
and batched calls are the same arithmetic.

Registry: :data:`CONTROLLERS` maps an environment name (the keys of
:data:`gear_env.registry.ENVS`: ``"DropTest"``, ``"Retraction"``, ``"Actuator"``) to
``{controller name: factory}``; a factory is called as ``factory(config, **calibration)``
(a :class:`Controller` subclass is one).  An environment's classical controllers live
in ``baselines.<module>`` (its :attr:`gear_env.registry.EnvSpec.module`), imported on
first lookup.  Trained agents plug in as controllers named ``agent:<algo>`` through
:data:`AGENT_LOADERS` (``algo → loader(env_name, config, **calibration) → Controller``;
:class:`PolicyController` wraps any ``obs → action`` callable such as a
Stable-Baselines3 model), resolved by :func:`make_controller`.

Plugins: a package that provides controllers declares an entry point in the group
:data:`PLUGIN_GROUP` (``gear_env.controllers``), a callable ``register() -> list of
controller names``; :func:`load_plugins` calls them (the benchmark's command line does, so
that the agents the ``agents`` package ships are ranked without ``baselines`` importing it).
"""

import importlib
import importlib.metadata
import warnings
from collections.abc import Callable

import numpy as np

from gear_env import registry

#: ``{env name: {controller name: factory(config, **calibration) -> Controller}}``.
CONTROLLERS: dict[str, dict[str, Callable]] = {name: {} for name in registry.ENVS}

#: The entry-point group of the controller plugins (:func:`load_plugins`).
PLUGIN_GROUP = "gear_env.controllers"

#: ``{algo: loader(env_name, config, **calibration) -> Controller}`` for controllers named ``agent:<algo>``.
AGENT_LOADERS: dict[str, Callable] = {}

AGENT_PREFIX = "agent:"


class Controller:
    """Base class: observations to actions, single or batched, with resettable state.

    Args:
        config: the environment's nominal configuration (what the designer knows).
        scales: the observation's calibration (SI per unit of each channel) that the benchmark passes
            (``factory(config, **calibration)``); default: the environment's
            :meth:`gear_env.registry.EnvSpec.observation_scales` of ``config``.

    Attributes:
        name: the controller's name in the registry and the leaderboard.
        env_name: the environment it is for (a key of :data:`CONTROLLERS`).
        config: the nominal configuration it was designed on.
        scales: the calibration, a dict; ``None`` where none was given and the class names no registered
            environment when constructed (:class:`PolicyController` sets its ``env_name`` after).
        obs_dim, act_dim: observation and action sizes.
        num_envs: the batch size its state is sized for (``None`` before the first call or
            after ``reset()`` without a size: sized by the next call).
    """

    name = "controller"
    env_name = ""
    obs_dim = 0
    act_dim = 1

    def __init__(self, config, scales: dict | None = None):
        self.config = config
        self.num_envs = None
        if scales is None and self.env_name in registry.ENVS:
            scales = registry.spec(self.env_name).observation_scales(config)
        self.scales = None if scales is None else dict(scales)

    def reset(self, num_envs: int | None = None) -> None:
        """Clear the internal state (integrators, filters, estimators) for ``num_envs`` environments.

        ``None`` leaves the size to the next call of :meth:`act`.
        """
        self.num_envs = None if num_envs is None else int(num_envs)
        if self.num_envs is not None:
            self._reset_state(self.num_envs)

    def reset_envs(self, mask: np.ndarray) -> None:
        """Clear the state of the masked environments only (after an autoreset of a vector env)."""
        if self.num_envs is None:
            return
        fresh = type(self).__new__(type(self))
        fresh.__dict__.update(self.__dict__)
        fresh._reset_state(self.num_envs)
        for key, value in fresh.state_arrays().items():
            getattr(self, key)[mask] = value[mask]

    def act(self, obs) -> np.ndarray:
        """Actions for ``obs`` of shape ``(obs_dim,)`` (one env) or ``(N, obs_dim)`` (a batch), float32.

        A later version of an environment appends channels to its observation (``DropTest-v1``'s wheel speed):
        a controller designed for the first ``obs_dim`` reads those and ignores the rest.
        """
        obs = np.asarray(obs, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        if batch.ndim != 2 or (self.obs_dim and batch.shape[1] < self.obs_dim):
            raise ValueError(
                f"{self.name}: obs must have shape ({self.obs_dim},) or (N, {self.obs_dim}), got {obs.shape}"
            )
        if self.obs_dim:
            batch = batch[:, : self.obs_dim]
        if self.num_envs != batch.shape[0]:
            self.reset(batch.shape[0])
        action = np.asarray(self._act(batch), dtype=np.float64).reshape(batch.shape[0], self.act_dim)
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        return action[0] if single else action

    __call__ = act

    # For subclasses ------------------------------------------------------------------------------

    def _reset_state(self, num_envs: int) -> None:
        """Allocate zeroed state arrays for ``num_envs`` environments (stateless controllers: nothing)."""

    def state_arrays(self) -> dict:
        """The per-environment state arrays (first axis ``num_envs``), by attribute name.

        A subclass keeps its state in attributes named ``_s_<name>`` (allocated by :meth:`_reset_state`); these
        are what :meth:`reset_envs` clears per environment and what a wrapper (such as a residual policy's base)
        copies between controllers.
        """
        return {k: v for k, v in self.__dict__.items() if k.startswith("_s_") and isinstance(v, np.ndarray)}

    def _act(self, obs: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def __repr__(self):
        return f"{type(self).__name__}(name={self.name!r})"


class PolicyController(Controller):
    """Adapter for a trained policy: ``policy(obs_batch) -> action_batch`` (e.g. ``lambda o: model.predict(o,
    deterministic=True)[0]`` of Stable-Baselines3), stateless; ``name`` is usually ``agent:<algo>``."""

    def __init__(self, config, policy: Callable, name: str, env_name: str, obs_dim: int = 0, act_dim: int = 1):
        super().__init__(config)
        self.policy = policy
        self.name = name
        self.env_name = env_name
        self.obs_dim = obs_dim
        self.act_dim = act_dim

    def _act(self, obs):
        return np.asarray(self.policy(obs.astype(np.float32)), dtype=np.float64)


def register(env_name: str, name: str | None = None):
    """Class decorator: add a controller factory to :data:`CONTROLLERS` ``[env_name]`` under ``name`` (default:
    its ``name`` attribute).

    Raises:
        ValueError: ``env_name`` is not an environment of :data:`gear_env.registry.ENVS` (a version's controllers
            are its environment's: ``"DropTest"``, not ``"DropTest-v1"``), or ``name`` is taken by another factory
            (the package's own controllers are loaded first, so that a user's ``"pid"`` is refused rather than
            replaced by the built-in one when it loads); a factory of the same module and qualified name (a
            reloaded module, a notebook cell run again) replaces it.
    """
    if env_name not in registry.ENVS:
        raise ValueError(f"env_name must be one of {sorted(registry.ENVS)} (versions share them), got {env_name!r}")

    def decorate(factory):
        key = name or factory.name
        table = _registered(env_name)  # the built-in ones first (during their own import: those so far)
        if key in table and _origin(table[key]) != _origin(factory):  # a redefinition (a reload) replaces
            raise ValueError(f"controller {key!r} of {env_name!r} is registered already ({table[key]!r})")
        table[key] = factory
        return factory

    return decorate


def _origin(factory) -> tuple:
    """Where a factory is defined: the same class run again (a reloaded module, a re-run cell) is the same."""
    return getattr(factory, "__module__", None), getattr(factory, "__qualname__", repr(factory))


def register_agent(algo: str, loader: Callable) -> None:
    """Make ``agent:<algo>`` resolvable: ``loader(env_name, config, **calibration) -> Controller``."""
    AGENT_LOADERS[algo] = loader


def controller_names(env_name: str) -> list[str]:
    """The registered classical controllers of ``env_name`` plus the ``agent:<algo>`` names loadable for it.

    A loader may declare the environments it has policies for in an ``env_names`` attribute;
    one without it is offered for every environment.
    """
    agents = [algo for algo, loader in AGENT_LOADERS.items() if env_name in getattr(loader, "env_names", (env_name,))]
    return list(_registered(env_name)) + [AGENT_PREFIX + algo for algo in agents]


def controller_module(env_name: str) -> str | None:
    """The module whose import registers ``env_name``'s classical controllers: ``baselines.<module>`` of the
    environment's registry entry (``None`` for a name the registry does not know)."""
    env = registry.ENVS.get(env_name)
    return None if env is None else f"baselines.{env.module}"


def _registered(env_name: str) -> dict:
    """``CONTROLLERS[env_name]``, importing the module that registers them first (``{}`` for other names).

    Imported on first lookup, so that ``make_controller`` works without the caller importing the module, as
    ``agents.load(...).controller`` does.
    """
    module = controller_module(env_name)
    if module is not None:
        importlib.import_module(module)
    return CONTROLLERS.get(env_name, {})


def load_plugins() -> list[str]:
    """Call every ``register()`` entry point of the :data:`PLUGIN_GROUP` group; returns the controller names
    they registered (the ``agents`` package's registers its shipped policies as ``agent:<algo>`` when
    Stable-Baselines3 and torch are installed, nothing otherwise).

    A plugin that fails to load or register is skipped with a warning.  Not cached: registering again is
    harmless, and a test that restores :data:`AGENT_LOADERS` gets the plugins back on the next call.
    """
    names = []
    for entry in importlib.metadata.entry_points(group=PLUGIN_GROUP):
        try:
            names += list(entry.load()() or ())
        except Exception as error:  # a broken plugin must not stop the benchmark
            warnings.warn(f"controller plugin {entry.name!r} ({entry.value}) failed: {error!r}", stacklevel=2)
    return list(dict.fromkeys(names))


def make_controller(env_name: str, name: str, config, **calibration) -> Controller:
    """Build controller ``name`` (a registry name or ``agent:<algo>``) for ``env_name`` from its nominal config."""
    if name.startswith(AGENT_PREFIX):
        algo = name[len(AGENT_PREFIX) :]
        if algo not in AGENT_LOADERS:
            raise KeyError(f"no agent loader for {name!r}; register one with register_agent({algo!r}, loader)")
        return AGENT_LOADERS[algo](env_name, config, **calibration)
    table = _registered(env_name)
    if name not in table:
        known = ", ".join(table)
        raise KeyError(f"unknown controller {name!r} for {env_name!r}; known: {known}")
    return table[name](config, **calibration)


def rollout(env, controller: Controller, seed: int | None = 0, options: dict | None = None, history: bool = False):
    """Run every sub-environment of a vector ``env`` through one episode under ``controller``.

    The environment must report ``info["metrics"]`` (a dict of arrays with ``_key`` masks) on the
    step an episode ends, as the package's vector environments do with ``record_metrics=True``;
    sub-environments that ended are stepped on (autoreset) but only their first episode counts.

    Returns:
        ``(metrics, trace)``: a list of one metrics dict per sub-environment and, with
        ``history``, an array ``(steps + 1, num_envs, obs_dim + act_dim)`` of observations and the
        actions taken on them (``None`` otherwise).
    """
    n = env.num_envs
    obs, _ = env.reset(seed=seed, options=options)
    controller.reset(n)
    done = np.zeros(n, dtype=bool)
    results = [None] * n
    trace = []
    while not done.all():
        action = controller.act(obs)
        if history:
            trace.append(np.concatenate([obs, action], axis=1))
        obs, _, terminated, truncated, info = env.step(action)
        ended = (terminated | truncated) & ~done
        if ended.any():
            metrics = info["metrics"]
            for i in np.flatnonzero(ended):
                results[i] = {k: v[i].item() for k, v in metrics.items() if not k.startswith("_")}
            done |= ended
            controller.reset_envs(ended)
    if history:
        trace.append(np.concatenate([obs, np.full((n, controller.act_dim), np.nan, dtype=np.float32)], axis=1))
    return results, (np.array(trace) if history else None)
