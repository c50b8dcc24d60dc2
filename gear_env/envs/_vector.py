"""Machinery shared by the package's environments: batched core, single env, native vector env, drawing.

Each environment is three classes over one batched core, as
:mod:`gear_env.envs.drop_test` set out:

* a :class:`Simulator` subclass, the one place wiring physics, reward,
  observation and termination for ``N`` members (a compiled per-member
  update kernel, scenario knobs, recorded trajectories for the metrics);
* a :class:`GearEnv` subclass (``gymnasium.Env``), the core with one member;
* a :class:`GearVectorEnv` subclass (``gymnasium.vector.VectorEnv``), the core
  with ``num_envs`` members stepped by one batched integrator call, with
  ``NEXT_STEP``, ``SAME_STEP`` and ``DISABLED`` autoreset and self-truncation.

This module holds what does not depend on the physics: autoreset
bookkeeping, info packing, spaces, scenario draws and validation, the
matplotlib viewer and a small NumPy canvas for ``rgb_array`` frames.
"""

import math
import numbers
from itertools import product

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from gear_env._jit import kernel, threaded_kernel
from gear_env.physics import integrate


def compile_update(function):
    """``(serial, threaded)`` compilations of a per-batch update, as the integrator: threads for large batches."""
    return kernel(function), threaded_kernel(function)


@kernel
def write_observation(values, obs, i, low, high):
    """Write ``values`` clipped to ``[low, high]`` into ``obs[i]``; ``False`` (nothing written) if one is not finite.

    Clipped in float64 to bounds exact in float32, so the cast stays inside the space.
    """
    for k in range(obs.shape[1]):
        if not np.isfinite(values[k]):
            return False
    for k in range(obs.shape[1]):
        obs[i, k] = min(max(values[k], low[k]), high[k])
    return True


def check_range(name, value):
    """``None`` or a finite ``(low, high)`` pair of floats with ``low <= high``; ``ValueError`` naming ``name``."""
    if value is None:
        return None
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be None or a (low, high) pair of numbers, got {value!r}") from error
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise ValueError(f"{name} must be a finite (low, high) pair with low <= high, got {value!r}")
    return low, high


def check_weight(name, value):
    """A finite non-negative reward weight, as a float; ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")
    return float(value)


def check_number(name, value):
    """A finite real number (not a bool), as a float; ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def as_mode(mode) -> AutoresetMode:
    """An :class:`AutoresetMode` from itself or its value."""
    try:
        return mode if isinstance(mode, AutoresetMode) else AutoresetMode(mode)
    except ValueError as error:
        raise ValueError(f"autoreset_mode must be an AutoresetMode or its value, got {mode!r}") from error


def box_spaces(low, high):
    """``(action, observation)`` spaces: the ``Box(-1, 1, (1,))`` action and a float32 observation box."""
    action = spaces.Box(-1.0, 1.0, (1,), np.float32)
    observation = spaces.Box(np.asarray(low, np.float32).copy(), np.asarray(high, np.float32).copy(), dtype=np.float32)
    return action, observation


class Simulator:
    """Base of the batched cores: ``N`` members advanced together.

    A subclass sets the class attributes below, builds its own per-member
    arrays, calls :meth:`_setup`, and implements :meth:`pack`, :meth:`_start`,
    :meth:`_kernel`, :meth:`with_knob`, :meth:`_episode_metrics` and
    :meth:`frame`.  A member's *episode* is what :meth:`scenario` draws: the
    config (or a small frozen object around it) that :meth:`pack` turns into a
    parameter row.

    Arrays (one row per member): ``state``, ``params``, ``command`` ``(N, 1)``
    (the input held over the last step), ``obs`` float32, ``sensed`` (the SI
    values of :attr:`INFO_KEYS`), ``reward``, ``terminated``, ``steps`` (since
    the member's reset) and, with ``record``, ``trajectory``
    ``(capacity, N, len(RECORD))`` (grows on demand).
    """

    #: Noun for messages ("drop test").
    NAME = "simulation"
    #: The config the environments use when given none.
    DEFAULT_CONFIG = None
    #: The integrator's model id.
    MODEL = -1
    #: Names of the state columns, for the non-finite-state error.
    STATE = ()
    #: Scenario knobs ``reset(options=...)`` may pin, and the constructor keyword of each one's range.
    KNOBS = ()
    KNOB_RANGES = {}
    #: Keys of ``info`` (SI), in the order of the ``sensed`` columns.
    INFO_KEYS = ()
    #: Columns of the recorded trajectory.
    RECORD = ()
    #: Observation bounds (float32).
    OBS_LOW = np.zeros(0, np.float32)
    OBS_HIGH = np.zeros(0, np.float32)

    @classmethod
    def duration_steps_for(cls, config) -> int:
        """Steps of a full-length episode of ``config``."""
        return int(round(config.duration / config.time_step))

    def _setup(self, num_members, config, nominal, given_ranges, record, capacity, dt, max_substep):
        """The common arrays and the validated scenario ranges; the subclass calls it from ``__init__``."""
        if isinstance(num_members, bool) or not isinstance(num_members, numbers.Integral) or num_members < 1:
            raise ValueError(f"num_members must be a positive integer, got {num_members!r}")
        self.config = config
        self.nominal = nominal
        self.ranges = {knob: check_range(self.KNOB_RANGES[knob], given_ranges[knob]) for knob in self.KNOBS}
        self._check_corners()
        self.num_members = n = int(num_members)
        self.dt = dt
        self.max_substep = max_substep
        self.duration_steps = self.duration_steps_for(config)
        self._nominal_params = self.pack(nominal)
        self.state = np.zeros((n, len(self.STATE)))
        self.params = np.tile(self._nominal_params, (n, 1))
        self.command = np.zeros((n, 1))
        self.steps = np.zeros(n, dtype=np.int64)
        self.obs = np.zeros((n, len(self.OBS_LOW)), dtype=np.float32)
        self.sensed = np.zeros((n, len(self.INFO_KEYS)))
        self.reward = np.zeros(n)
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.configs = [nominal] * n
        self.record = record
        capacity = self.duration_steps + 1 if capacity is None else int(capacity)
        self.trajectory = np.zeros((capacity if record else 0, n, len(self.RECORD)))
        self._all = np.ones(n, dtype=np.bool_)
        self._none = np.zeros(n, dtype=np.bool_)
        self._bad = np.zeros(n, dtype=np.bool_)
        # Chosen once, not per step: the single environment calls the serial kernels directly.
        self._threaded = n >= integrate.THREADED_MIN_BATCH

    # Hooks ----------------------------------------------------------------------------------------

    def pack(self, episode) -> np.ndarray:
        """The packed parameter row of an episode."""
        raise NotImplementedError

    def with_knob(self, episode, name: str, value: float):
        """``episode`` with one knob set (SI); the config dataclasses validate it."""
        raise NotImplementedError

    def knob_unit(self, knob: str) -> float:
        """What a drawn value of ``knob`` is multiplied by (a range given as a factor); 1 for SI ranges."""
        return 1.0

    def _start(self, i: int, episode) -> None:
        """Put member ``i`` at the start of ``episode`` (its ``params`` row is already packed)."""
        raise NotImplementedError

    def _kernel(self, threaded: bool, mask: np.ndarray, fresh: bool) -> int:
        """Run the compiled update of the masked members; return how many have a non-finite state."""
        raise NotImplementedError

    def _episode_metrics(self, i: int, time: np.ndarray, series: np.ndarray) -> dict:
        """Figures of merit of member ``i`` from its recorded ``series`` ``(steps + 1, len(RECORD))``."""
        raise NotImplementedError

    def frame(self, i: int) -> np.ndarray:
        """An ``rgb_array`` picture of member ``i``."""
        raise NotImplementedError

    def command_of(self, action):
        """The held input of a clipped action (float or array); the servo signal itself by default."""
        return action

    # Scenarios ------------------------------------------------------------------------------------

    def _check_corners(self):
        # The constraints between knobs are monotone, so the corners of the range box suffice.
        axes = [
            [(knob, value) for value in self.ranges[knob]] if self.ranges[knob] else [(knob, None)]
            for knob in self.KNOBS
        ]
        for corner in product(*axes):
            values = dict(corner)
            try:
                self._build(values)
            except ValueError as error:
                names = ", ".join(self.KNOB_RANGES[k] for k, v in values.items() if v is not None)
                raise ValueError(f"scenario ranges ({names}) admit an invalid config at {values}: {error}") from error

    def _build(self, draws: dict):
        """The episode of drawn knob values (``None`` keeps the nominal value)."""
        episode = self.nominal
        for knob in self.KNOBS:
            value = draws.get(knob)
            if value is not None:
                episode = self.with_knob(episode, knob, value * self.knob_unit(knob))
        return episode

    def scenario(self, rng: np.random.Generator, options: dict | None = None):
        """Draw one member's episode: every randomized knob from ``rng`` (always all, in :attr:`KNOBS`
        order, so pinning one does not shift the others' draws), then the pins of ``options``."""
        draws = {knob: float(rng.uniform(*bounds)) for knob, bounds in self.ranges.items() if bounds is not None}
        episode = self._build(draws) if draws else self.nominal
        for key, value in (options or {}).items():
            if key not in self.KNOBS:
                raise ValueError(f"unknown reset option {key!r}; known: {', '.join(self.KNOBS)}")
            value = check_number(f"reset option {key!r}", value)
            try:
                episode = self.with_knob(episode, key, value)
            except ValueError as error:
                raise ValueError(f"reset option {key!r}={value!r} gives an invalid {self.NAME}: {error}") from error
        return episode

    # Stepping -------------------------------------------------------------------------------------

    def reset_members(self, mask: np.ndarray, episodes) -> None:
        """Start the masked members with ``episodes`` (one per masked member, in order)."""
        index = np.flatnonzero(mask)
        for i, episode in zip(index, episodes, strict=True):
            if episode is not self.configs[i]:
                self.params[i] = self._nominal_params if episode is self.nominal else self.pack(episode)
                self.configs[i] = episode
            self._start(i, episode)
        self._update(mask, fresh=True)

    def set_command(self, actions: np.ndarray, mask: np.ndarray | None = None) -> None:
        """Map actions ``(N,)`` in ``[-1, 1]`` (clipped) to held inputs; raise on NaN/inf before any change."""
        if not np.isfinite(actions).all():
            bad = np.flatnonzero(~np.isfinite(actions))
            raise ValueError(f"action must be finite, got {actions[bad].tolist()} for member(s) {bad.tolist()}")
        value = self.command_of(np.clip(actions, -1.0, 1.0))
        if mask is None:
            self.command[:, 0] = value
        else:
            self.command[mask, 0] = value[mask]

    def set_command_one(self, value: float) -> None:
        """:meth:`set_command` for a single member without array work (same arithmetic, bit for bit)."""
        if not math.isfinite(value):
            raise ValueError(f"action must be finite, got {value!r}")
        self.command[0, 0] = self.command_of(min(max(value, -1.0), 1.0))

    def step(self, mask: np.ndarray | None = None) -> None:
        """Advance the masked members (all by default) one time step with the held commands."""
        if mask is None:
            advance = integrate.advance_threaded if self._threaded else integrate.advance_serial
            advance(self.MODEL, self.state, self.params, self.command, self.dt, self.max_substep)
            mask = self._all
        else:
            index = np.flatnonzero(mask)
            if index.size:
                sub = self.state[index]
                integrate.advance(self.MODEL, sub, self.params[index], self.command[index], self.dt, self.max_substep)
                self.state[index] = sub
        top = self.steps[0] if self.num_members == 1 else self.steps.max()
        if self.record and top + 1 >= self.trajectory.shape[0]:
            grown = np.zeros((2 * self.trajectory.shape[0],) + self.trajectory.shape[1:])
            grown[: self.trajectory.shape[0]] = self.trajectory
            self.trajectory = grown
        self._update(mask, fresh=False)

    def _update(self, mask, fresh):
        if self._kernel(self._threaded, mask, fresh):
            bad = int(np.flatnonzero(self._bad)[0])
            named = ", ".join(f"{k}={v!r}" for k, v in zip(self.STATE, self.state[bad].tolist(), strict=True))
            raise FloatingPointError(
                f"{self.NAME} member {bad}: the integration produced a non-finite state ({named}) "
                f"at t={(self.steps[bad] + (not fresh)) * self.dt:.6g} s; reset the environment"
            )

    def metrics(self, i: int) -> dict:
        """Figures of merit of member ``i``'s episode so far (from the recorded trajectory)."""
        if not self.record:
            raise RuntimeError("this simulator does not record trajectories (record=False)")
        end = int(self.steps[i]) + 1
        return self._episode_metrics(i, np.arange(end) * self.dt, self.trajectory[:end, i])

    def info(self, i: int) -> dict:
        """The SI ``info`` of member ``i`` (:attr:`INFO_KEYS`)."""
        return dict(zip(self.INFO_KEYS, self.sensed[i].tolist(), strict=True))


_HEADLESS_BACKENDS = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}


class Viewer:
    """Matplotlib window for ``render_mode="human"``, opened on first use."""

    def __init__(self, fps):
        self.fps = fps
        self.figure = None

    def show(self, frame):
        import matplotlib.pyplot as plt

        if self.figure is None:
            plt.ion()
            self.figure, axes = plt.subplots()
            axes.set_axis_off()
            self.image = axes.imshow(frame)
        else:
            self.image.set_data(frame)
        if plt.get_backend().lower() in _HEADLESS_BACKENDS:
            self.figure.canvas.draw()  # no screen (CI, Agg): draw off-screen instead of warning every frame
        else:
            plt.pause(1.0 / self.fps)

    def close(self):
        if self.figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self.figure)
            self.figure = None


class Canvas:
    """A white ``(height, width, 3)`` uint8 image with clipped rectangle, line, disc and point drawing."""

    def __init__(self, height: int, width: int):
        self.image = np.full((height, width, 3), 255, dtype=np.uint8)
        self.height, self.width = height, width

    def fill(self, top, bottom, left, right, colour):
        """The rectangle of rows ``[top, bottom)`` and columns ``[left, right)``, rounded and clipped."""
        top, bottom = int(np.clip(round(top), 0, self.height)), int(np.clip(round(bottom), 0, self.height))
        left, right = int(np.clip(round(left), 0, self.width)), int(np.clip(round(right), 0, self.width))
        if bottom > top and right > left:
            self.image[top:bottom, left:right] = colour

    def points(self, cols, rows, colour, size: int = 1):
        """Squares of ``size`` pixels centred on each ``(col, row)``; those off the image are skipped."""
        cols = np.rint(np.asarray(cols, dtype=float)).astype(np.int64).ravel()
        rows = np.rint(np.asarray(rows, dtype=float)).astype(np.int64).ravel()
        for dr in range(-(size // 2), size - size // 2):
            for dc in range(-(size // 2), size - size // 2):
                r, c = rows + dr, cols + dc
                inside = (r >= 0) & (r < self.height) & (c >= 0) & (c < self.width)
                self.image[r[inside], c[inside]] = colour

    def line(self, col0, row0, col1, row1, colour, width: int = 1):
        """A straight segment, ``width`` pixels thick."""
        count = int(max(abs(col1 - col0), abs(row1 - row0))) + 2
        self.points(np.linspace(col0, col1, count), np.linspace(row0, row1, count), colour, width)

    def disc(self, col, row, radius, colour):
        """A filled disc."""
        r0, r1 = max(int(row - radius), 0), min(int(row + radius) + 1, self.height)
        c0, c1 = max(int(col - radius), 0), min(int(col + radius) + 1, self.width)
        if r1 <= r0 or c1 <= c0:
            return
        rr, cc = np.mgrid[r0:r1, c0:c1]
        inside = (rr - row) ** 2 + (cc - col) ** 2 <= radius**2
        self.image[rr[inside], cc[inside]] = colour


def load_colour(fraction: float):
    """Blue (no load) to red (full load) for a load fraction clipped to ``[0, 1]``."""
    load = float(np.clip(fraction, 0.0, 1.0))
    return (int(255 * load), 40, int(255 * (1.0 - load)))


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
        self.core = self.Simulator(1, config, **kwargs)
        self.config = self.core.config
        self.action_space, self.observation_space = box_spaces(self.core.OBS_LOW, self.core.OBS_HIGH)
        self._render_every = max(1, round(1.0 / (self.metadata["render_fps"] * self.core.dt)))
        self._viewer = None
        self.core.reset_members(self.core._all, [self.core.nominal])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        episode = self.core.scenario(self.np_random, options)
        self.core.reset_members(self.core._all, [episode])
        if self.render_mode == "human":
            self.render()
        return self.core.obs[0].copy(), self.core.info(0)

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)
        if action.size != 1:
            raise ValueError(f"action must have shape (1,), got shape {action.shape}")
        core = self.core
        core.set_command_one(action.item())
        core.step()
        terminated = bool(core.terminated[0])
        info = core.info(0)
        if terminated or core.steps[0] >= core.duration_steps:
            info["metrics"] = core.metrics(0)
        if self.render_mode == "human" and core.steps[0] % self._render_every == 0:
            self.render()
        return core.obs[0].copy(), float(core.reward[0]), terminated, False, info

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
    ``_key`` masks, ``info["metrics"]`` for the sub-environments whose episode
    ended this step (in ``final_info`` with ``SAME_STEP``).  Sub-environment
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
        config = self.Simulator.DEFAULT_CONFIG if config is None else config
        duration_steps = self.Simulator.duration_steps_for(config)
        self.max_episode_steps = duration_steps if max_episode_steps is None else int(max_episode_steps)
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be positive, got {max_episode_steps!r}")
        self.core = self.Simulator(
            num_envs,
            config,
            record=record_metrics,
            capacity=max(self.max_episode_steps, duration_steps) + 1,
            **kwargs,
        )
        self.num_envs = self.core.num_members
        self.config = self.core.config
        self.single_action_space, self.single_observation_space = box_spaces(self.core.OBS_LOW, self.core.OBS_HIGH)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._actions = np.zeros(self.num_envs)
        self.core.reset_members(self.core._all, [self.core.nominal] * self.num_envs)

    def _seed(self, i, seed):
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)

    def reset(self, *, seed=None, options=None):
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, numbers.Integral):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed must be None, an int or {n} seeds, got {len(seeds)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=np.bool_)
        else:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True entry")
        index = np.flatnonzero(mask)
        for i in index:
            self._seed(i, seeds[i])
        episodes = [self.core.scenario(self._rngs[i], options) for i in index]
        self.core.reset_members(mask, episodes)
        self._autoreset[mask] = False
        return self.core.obs.copy(), self._sensed_info(mask)

    def step(self, actions):
        core = self.core
        actions = np.asarray(actions, dtype=np.float64)
        if actions.size != self.num_envs:
            raise ValueError(f"actions must have shape ({self.num_envs}, 1), got {actions.shape}")
        self._actions[:] = actions.reshape(-1)
        mode = self.autoreset_mode
        if mode == AutoresetMode.DISABLED and self._autoreset.any():
            raise RuntimeError(
                f"sub-environments {np.flatnonzero(self._autoreset).tolist()} ended; "
                "reset them with reset(options={'reset_mask': mask}) before stepping (autoreset_mode DISABLED)"
            )
        core.set_command(self._actions)
        restarting = self._autoreset if mode == AutoresetMode.NEXT_STEP else core._none
        if restarting.any():
            stepped = ~restarting
            core.step(stepped)
            restart = restarting.copy()
            core.reset_members(restart, [core.scenario(self._rngs[i]) for i in np.flatnonzero(restart)])
            core.reward[restart] = 0.0
            core.terminated[restart] = False
        else:
            stepped = core._all
            core.step()
        terminated = core.terminated.copy()
        truncated = np.logical_and(core.steps >= self.max_episode_steps, stepped)
        rewards = core.reward.copy()
        ended = np.flatnonzero(terminated | truncated)
        infos = self._sensed_info(None)
        reported = ended if core.record else ()
        if mode == AutoresetMode.SAME_STEP and ended.size:
            # As SyncVectorEnv: the ended episode's last observation and info move to final_obs / final_info.
            for i in ended:
                final = core.info(i)
                if core.record:
                    final["metrics"] = core.metrics(i)
                infos = self._add_info(infos, {"final_obs": core.obs[i].copy(), "final_info": final}, i)
            mask = np.zeros(self.num_envs, dtype=np.bool_)
            mask[ended] = True
            core.reset_members(mask, [core.scenario(self._rngs[i]) for i in ended])
            fresh = self._sensed_info(None)
            for key in fresh:
                if not key.startswith("_"):
                    infos[key][mask] = fresh[key][mask]
        else:
            for i in reported:
                infos = self._add_info(infos, {"metrics": core.metrics(i)}, i)
        if mode != AutoresetMode.SAME_STEP:
            self._autoreset = terminated | truncated
        return core.obs.copy(), rewards, terminated, truncated, infos

    def _sensed_info(self, mask):
        sensed = self.core.sensed
        present = np.ones(self.num_envs, dtype=np.bool_) if mask is None else mask.copy()
        infos = {}
        for k, key in enumerate(self.core.INFO_KEYS):
            column = sensed[:, k].copy()
            if mask is not None:
                column[~mask] = 0.0
            infos[key] = column
            infos["_" + key] = present.copy()
        return infos

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self.core.frame(i) for i in range(self.num_envs))
