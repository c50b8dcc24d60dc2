"""The single and native vector environment bases over a :class:`~gear_env.envs.core.Simulator`.

* :class:`GearEnv` (``gymnasium.Env``): the core with one member;
* :class:`GearVectorEnv` (``gymnasium.vector.VectorEnv``): the core with
  ``num_envs`` members stepped by one batched integrator call, with
  ``NEXT_STEP``, ``SAME_STEP`` and ``DISABLED`` autoreset and self-truncation.

This module holds autoreset bookkeeping, info packing and spaces.
"""

import difflib
import inspect
import numbers
import warnings

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from gear_env.envs.checks import as_mode, check_count, check_flag, check_options, check_seed
from gear_env.envs.core import Simulator
from gear_env.envs.rendering import Viewer

# The modes as module names: looking a member up on an Enum class costs more than the comparison itself.
_NEXT_STEP, _SAME_STEP, _DISABLED = AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED


def box_spaces(low, high):
    """``(action, observation)`` spaces: the ``Box(-1, 1, (1,))`` action and a float32 observation box."""
    action = spaces.Box(-1.0, 1.0, (1,), np.float32)
    observation = spaces.Box(np.asarray(low, np.float32).copy(), np.asarray(high, np.float32).copy(), dtype=np.float32)
    return action, observation


def _one_float(action) -> float | None:
    """A float array of one element as its Python float (exact, and cheaper than the conversion to a float64
    array), else ``None``: half, single or double precision, any shape."""
    if type(action) is np.ndarray and action.size == 1 and action.dtype.char in "efd":
        return action.item()
    return None


#: The core's own keywords, which the environments set: ``record`` (what ``info["metrics"]`` is computed from)
#: and ``capacity`` (the recorded steps).
_CORE_KEYWORDS = ("record", "capacity")


def scenario_keywords(simulator: type) -> list[str]:
    """The keyword arguments a :class:`Simulator` subclass takes after its config (a version that passes the rest
    on, ``**v0_options``, takes its parent's too), less the core's own (:data:`_CORE_KEYWORDS`)."""
    names = []
    for cls in simulator.__mro__:
        if "__init__" not in vars(cls):
            continue
        parameters = inspect.signature(cls.__init__).parameters.values()
        names += [p.name for p in parameters if p.kind is p.KEYWORD_ONLY and p.name not in names]
        if not any(p.kind is p.VAR_KEYWORD for p in parameters):
            break
    return [name for name in names if name not in _CORE_KEYWORDS]


def _simulator_kwargs(kwargs: dict, instead: str, simulator: type, own: tuple) -> dict:
    """``kwargs`` for ``simulator``; ``ValueError`` for a keyword of the core's own, naming ``instead``, and
    ``TypeError`` for one it does not take, listing those it does with the environment's ``own`` (rather than
    the core's ``TypeError``, which names an internal class and lists nothing)."""
    for name in _CORE_KEYWORDS:
        if name in kwargs:
            raise ValueError(f"{name!r} is set by the environment, not an argument of it; {instead}")
    known = scenario_keywords(simulator)
    for name in kwargs:
        if name in known:
            continue
        later = [cls for cls in _subclasses(simulator) if name in scenario_keywords(cls)]
        # A knob given as a value: the environments take ranges (``sink_rate_range``), a reset its value.
        close = [f"{name}_range"] if f"{name}_range" in known else difflib.get_close_matches(name, known, 1, 0.75)
        if later:
            hint = f" (an argument of the {later[0].NAME} environment, a later version)"
        else:
            hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise TypeError(
            f"the {simulator.NAME} environment got an unexpected keyword argument {name!r}{hint}; "
            f"it takes {', '.join(own + tuple(known))}"
        )
    return kwargs


def warn_if_cut(simulator: type, config, steps: int | None) -> None:
    """Warn where a vector environment's episodes would end after ``steps`` (its ``max_episode_steps``, ``None``:
    the config's own) that are the default config's length while ``config``'s duration is another: made through
    ``gym.make_vec``, a config with another duration keeps the registered length unless it is passed too.  (The
    single environment cannot see its ``TimeLimit``, so the same mistake through ``gym.make`` is only
    documented.)"""
    own = simulator.duration_steps_for(config)
    if steps is not None and steps == simulator.duration_steps_for(simulator.DEFAULT_CONFIG) != own:
        warnings.warn(
            f"config.duration is {config.duration!r} s ({own} steps), but the episodes end after {steps} steps, "
            f"the registered max_episode_steps of the default config; pass max_episode_steps={own} as well",
            stacklevel=3,
        )


def _subclasses(cls: type) -> list[type]:
    """Every subclass of ``cls``, depth first (a version's simulator subclasses the one before it)."""
    return [sub for direct in cls.__subclasses__() for sub in (direct, *_subclasses(direct))]


def _snapshot(generator) -> tuple:
    """What :func:`_restore` needs to put ``generator`` (or ``None``) back as it is now."""
    return generator, None if generator is None else generator.bit_generator.state


def _restore(snapshot) -> np.random.Generator | None:
    """The generator of a :func:`_snapshot`, in the state it had then."""
    generator, state = snapshot
    if generator is not None:
        generator.bit_generator.state = state
    return generator


def _real_array(actions, name: str) -> np.ndarray:
    """``actions`` as a float64 array; ``ValueError`` naming ``name`` for what is not real numbers (strings,
    bools, complex, None)."""
    given = np.asarray(actions)
    if given.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be real numbers, got {actions!r} (dtype {given.dtype})")
    return given.astype(np.float64, copy=False)


def _read_only_masks(keys: int, members: int) -> tuple:
    """``keys`` all-true ``(members,)`` bool rows, read-only: a step's ``info`` masks, made once rather than
    one copy and a view per key every step."""
    masks = np.ones((keys, members), dtype=np.bool_)
    masks.flags.writeable = False
    return tuple(masks)


class GearEnv(gym.Env):
    """One member of a :class:`Simulator` subclass (:attr:`Simulator`) as a ``gymnasium.Env``.

    ``step`` adds ``info["metrics"]`` on a terminating step and on every step
    at or after the config's duration (the env cannot see ``TimeLimit``).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    Simulator = Simulator

    def __init__(self, config=None, render_mode: str | None = None, **kwargs):
        config = self.Simulator.DEFAULT_CONFIG if config is None else config
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        kwargs = _simulator_kwargs(
            kwargs,
            "the single environment records every episode for info['metrics']",
            self.Simulator,
            ("config", "render_mode"),
        )
        self.core = self.Simulator(1, config, **kwargs)
        self.config = self.core.config
        self.action_space, self.observation_space = box_spaces(self.core.OBS_LOW, self.core.OBS_HIGH)
        self._render_every = max(1, round(1.0 / (self.metadata["render_fps"] * self.core.dt)))
        self._viewer = None
        self.core.reset_members(self.core.all_members, [self.core.nominal])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        # A rejected reset (a bad seed or option) leaves the generator as it was: no draw, no reseeding.
        before, seeded = _snapshot(self._np_random), self._np_random_seed
        try:
            super().reset(seed=check_seed("seed", seed))
            episode = self.core.scenario(self.np_random, options)
        except Exception:
            self._np_random, self._np_random_seed = _restore(before), seeded
            raise
        self.core.reset_members(self.core.all_members, [episode])
        if self.render_mode == "human":
            self.render()
        return self.core.obs[0].copy(), self.core.info(0)

    def step(self, action):
        value = _one_float(action)
        if value is None:
            action = _real_array(action, "action")
            if action.size != 1:
                raise ValueError(f"action must have shape (1,), got shape {action.shape}")
            value = action.item()
        core = self.core
        core.set_command_one(value)
        core.step()
        # One member: item() gives its Python bool, int and float without indexing the arrays first.
        terminated = core.terminated.item()
        info = core.info(0)
        steps = core.steps.item()
        if terminated or steps >= core.duration_steps:
            info["metrics"] = core.metrics(0)
        if self.render_mode == "human" and steps % self._render_every == 0:
            self.render()
        return core.obs[0].copy(), core.reward.item(), terminated, False, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        frame = self.core.frame(0)
        if self.render_mode == "rgb_array":
            return frame
        if self._viewer is None:
            self._viewer = Viewer(self.metadata["render_fps"])
        self._viewer.show(frame)
        return None

    def close(self):
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_viewer"] = None  # a matplotlib window does not pickle
        return state


class GearVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` members of a :class:`Simulator` subclass stepped by one batched integrator call.

    Gymnasium 1.x vector conventions: ``info`` as a dict of arrays with
    ``_key`` masks (a step's masks of the sensed keys are read-only and shared
    between steps; a reset's are fresh), ``info["metrics"]`` for
    the sub-environments whose episode ended this step (in ``final_info`` with
    ``SAME_STEP``).  Sub-environment
    ``i`` reset with ``seed=s`` draws exactly as the single env's
    ``reset(seed=s + i)``, so the batch equals ``num_envs`` single
    environments with those seeds.  The environment truncates itself after
    ``max_episode_steps`` (``make_vec`` adds no ``TimeLimit`` to a vector entry
    point).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50, "autoreset_mode": AutoresetMode.NEXT_STEP}
    Simulator = Simulator

    def __init__(
        self,
        num_envs: int = 1,
        config=None,
        max_episode_steps: int | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        record_metrics: bool = True,
        render_mode: str | None = None,
        **kwargs,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.autoreset_mode = as_mode(autoreset_mode)
        self.metadata = dict(self.metadata, autoreset_mode=self.autoreset_mode)
        self.render_mode = render_mode
        num_envs = check_count("num_envs", num_envs)
        config = self.Simulator.check_config(self.Simulator.DEFAULT_CONFIG if config is None else config)
        duration_steps = self.Simulator.duration_steps_for(config)
        steps = duration_steps if max_episode_steps is None else check_count("max_episode_steps", max_episode_steps)
        warn_if_cut(self.Simulator, config, max_episode_steps)
        # A 0-d array: comparing the step counts with it is a third of the cost of comparing with a Python int.
        self._max_steps = np.array(steps, dtype=np.int64)
        self.core = self.Simulator(
            num_envs,
            config,
            record=check_flag("record_metrics", record_metrics),
            capacity=max(steps, duration_steps) + 1,
            **_simulator_kwargs(
                kwargs,
                "record_metrics=False stops the recording (and info['metrics'])",
                self.Simulator,
                ("num_envs", "config", "max_episode_steps", "autoreset_mode", "record_metrics", "render_mode"),
            ),
        )
        self.num_envs = self.core.num_members
        self.config = self.core.config
        self.single_action_space, self.single_observation_space = box_spaces(self.core.OBS_LOW, self.core.OBS_HIGH)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        keys = self.core.INFO_KEYS
        self._info_names = tuple((key, "_" + key) for key in keys)
        self._all_present = _read_only_masks(len(keys), self.num_envs)
        self.core.reset_members(self.core.all_members, [self.core.nominal] * self.num_envs)

    @property
    def max_episode_steps(self) -> int:
        """Steps after which a sub-environment truncates itself."""
        return int(self._max_steps)

    def __setstate__(self, state):
        self.__dict__.update(state)
        # Unpickled or deep-copied, the shared masks come back writable (NumPy keeps the flag on protocol 5 only).
        self._all_present = _read_only_masks(len(self._all_present), self.num_envs)

    def _member_seeds(self, seed) -> list:
        """Each member's seed: ``None``; an int ``s`` gives member ``i`` ``s + i``; or one int (or ``None``) each;
        every int non-negative, as the single environment's (:func:`check_seed`)."""
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
            first = check_seed("seed", seed)
            return [first + i for i in range(n)]
        # A 0-d array is not a list of seeds, and the single environment refuses it too.
        listed = isinstance(seed, (list, tuple)) or (isinstance(seed, np.ndarray) and seed.ndim == 1)
        seeds = list(seed) if listed else None
        if seeds is None or len(seeds) != n:
            raise ValueError(f"seed must be None, a non-negative int or a list of {n} of them (or None), got {seed!r}")
        return [check_seed(f"seed[{i}]", s) for i, s in enumerate(seeds)]

    def _seed(self, i, seed):
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)

    def _generator(self, i):
        """Member ``i``'s generator for an autoreset; unseeded, as ``reset(seed=None)`` makes it, when the
        environment is stepped to an episode's end before any reset."""
        self._seed(i, None)  # makes one only where the member has none
        return self._rngs[i]

    def reset(self, *, seed=None, options=None):
        n = self.num_envs
        seeds = self._member_seeds(seed)
        options = check_options(options)
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=np.bool_)
        else:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True entry")
        index = np.flatnonzero(mask)
        # A rejected reset (an option no scenario takes) leaves every generator as it was.
        members = [_snapshot(self._rngs[i]) for i in index]
        own, seeded = _snapshot(self._np_random), self._np_random_seed
        try:
            if isinstance(seed, numbers.Integral):
                # The vector env's own np_random, as Gymnasium's vector envs seed it (the members draw from theirs).
                super().reset(seed=int(seed))
            for i in index:
                self._seed(i, seeds[i])
            episodes = [self.core.scenario(self._rngs[i], options) for i in index]
        except Exception:
            for i, snapshot in zip(index, members, strict=True):
                self._rngs[i] = _restore(snapshot)
            self._np_random, self._np_random_seed = _restore(own), seeded
            raise
        self.core.reset_members(mask, episodes)
        self._autoreset[mask] = False
        return self.core.obs.copy(), self._sensed_info(mask)

    def step(self, actions):
        core = self.core
        # One member given a float array: its Python float, as the single environment takes it (the same
        # command bit for bit, without the conversion to a float64 array and the array work of a batch).
        one = _one_float(actions) if self.num_envs == 1 else None
        if one is None:
            actions = _real_array(actions, "actions")
            if actions.size != self.num_envs:
                raise ValueError(f"actions must have shape ({self.num_envs}, 1), got {actions.shape}")
        mode = self.autoreset_mode
        # count_nonzero is a plain C call, several times cheaper than ndarray.any() on a small batch.
        pending = np.count_nonzero(self._autoreset)
        if mode is _DISABLED and pending:
            raise RuntimeError(
                f"sub-environments {np.flatnonzero(self._autoreset).tolist()} ended; "
                "reset them with reset(options={'reset_mask': mask}) before stepping (autoreset_mode DISABLED)"
            )
        if one is None:
            core.set_command(actions.reshape(-1))
        else:
            core.set_command_one(one)
        if mode is _NEXT_STEP and pending:
            restart = self._autoreset
            core.step(~restart)
            core.reset_members(restart, [core.scenario(self._generator(i)) for i in np.flatnonzero(restart)])
            core.reward[restart] = 0.0
            core.terminated[restart] = False
        else:
            core.step()
        terminated = core.terminated.copy()
        # A member restarted above has steps 0, so it is not truncated.
        truncated = core.steps >= self._max_steps
        rewards = core.reward.copy()
        ended = terminated | truncated
        infos = self._sensed_info(None)
        if np.count_nonzero(ended):
            self._end_episodes(infos, np.flatnonzero(ended))
        if mode is not _SAME_STEP:
            self._autoreset = ended
        return core.obs.copy(), rewards, terminated, truncated, infos

    def _end_episodes(self, infos, ended):
        """Add the metrics of the members ``ended`` (indices) to ``infos``; with ``SAME_STEP`` also reset them.

        As ``SyncVectorEnv`` with ``SAME_STEP``: the ended episode's last observation and info move to
        ``final_obs`` / ``final_info`` and ``infos`` gets the new episode's.
        """
        core = self.core
        if self.autoreset_mode is not _SAME_STEP:
            if core.record:
                for i in ended:
                    self._add_info(infos, {"metrics": core.metrics(i)}, i)
            return
        for i in ended:
            final = core.info(i)
            if core.record:
                final["metrics"] = core.metrics(i)
            self._add_info(infos, {"final_obs": core.obs[i].copy(), "final_info": final}, i)
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        mask[ended] = True
        core.reset_members(mask, [core.scenario(self._generator(i)) for i in ended])
        fresh = self._sensed_info(None)
        for key in core.INFO_KEYS:
            infos[key][mask] = fresh[key][mask]

    def _sensed_info(self, mask):
        """The ``info`` of ``sensed``: the masked members' values (all by default), 0 elsewhere.

        The values are fresh arrays (rows of one copy); with every member present the ``_key`` masks are the
        read-only rows shared between steps (:func:`_read_only_masks`), fresh ones otherwise.
        """
        columns = self.core.sensed.T.copy()
        if mask is None:
            present = self._all_present
        else:
            columns[:, ~mask] = 0.0
            present = np.tile(mask, (len(columns), 1))
        # Each key followed by its mask, as Gymnasium's _add_info orders them; a plain loop over the names costs
        # about 1 us less than a dict built from chained zips (of an N = 1 step's 10), and indexing the rows
        # 0.5 us less than a strict zip over them (the rows match the names: both are INFO_KEYS).
        info = {}
        for k, (key, mask_key) in enumerate(self._info_names):
            info[key] = columns[k]
            info[mask_key] = present[k]
        return info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self.core.frame(i) for i in range(self.num_envs))
