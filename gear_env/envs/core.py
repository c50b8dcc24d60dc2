"""The batched core every environment is built on: :class:`Simulator` and its compiled-kernel helpers.

Each environment is three classes over one batched core, as
:mod:`gear_env.envs.drop_test` set out:

* a :class:`Simulator` subclass, the one place wiring physics, reward,
  observation and termination for ``N`` members (a compiled step kernel that
  integrates and updates each member, scenario knobs, recorded trajectories for the metrics);
* a :class:`~gear_env.envs.base.GearEnv` subclass (``gymnasium.Env``), the core with one member;
* a :class:`~gear_env.envs.base.GearVectorEnv` subclass (``gymnasium.vector.VectorEnv``), the core
  with ``num_envs`` members stepped by one compiled call.

This module holds what does not depend on the physics in the core: stepping
and recording, scenario draws, and the kernels' :func:`compile_step` and
:func:`write_observation`.
"""

import math
from itertools import product

import numpy as np

from gear_env._jit import compiled_entry, inline_kernel, kernel, threaded_kernel
from gear_env.envs.checks import check_count, check_flag, check_number, check_options, check_range
from gear_env.physics import integrate


def compile_step(function):
    """``(serial, threaded)`` compilations of an environment's step kernel, as the integrator's: threads for
    large batches."""
    return kernel(function), threaded_kernel(function)


@inline_kernel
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


def dict_of_values(keys: tuple):
    """A function taking a sequence of ``len(keys)`` values (exactly) to ``dict(zip(keys, values))``.

    The function is written once as a dict display, as :mod:`dataclasses` writes an ``__init__``: a step's
    ``info`` of 11 keys takes 0.6 us through it against 1.3 us through ``dict(zip(...))``, which makes a pair
    per key.
    """
    names = [f"value{k}" for k in range(len(keys))]
    unpacked = "".join(f"{name}, " for name in names)
    display = ", ".join(f"{key!r}: {name}" for key, name in zip(keys, names, strict=True))
    namespace = {"__name__": __name__}  # the function's module, for tracebacks
    exec(f"def dict_of_values(values):\n    ({unpacked}) = values\n    return {{{display}}}\n", namespace)
    return namespace["dict_of_values"]


class Simulator:
    """Base of the batched cores: ``N`` members advanced together.

    A subclass sets the class attributes below, builds its own per-member
    arrays, calls :meth:`_setup`, and implements :meth:`pack`, :meth:`_start`,
    :meth:`_kernel_call`, :meth:`with_knob`, :meth:`_episode_metrics` and
    :meth:`frame`.  A member's *episode* is what :meth:`scenario` draws: the
    config (or a small frozen object around it) that :meth:`pack` turns into a
    parameter row.

    Arrays (one row per member): ``state``, ``params``, ``command`` ``(N, 1)``
    (the input held over the last step), ``obs`` float32, ``sensed`` (the SI
    values of :attr:`INFO_KEYS`), ``reward``, ``terminated``, ``steps`` (since
    the member's reset) and, with ``record``, ``trajectory``
    ``(capacity, N, len(RECORD))`` (grows on demand); ``all_members``, the
    mask of every member (not to be written).  The arrays are written in
    place and never rebound, as a step over every member keeps them as its
    kernel's arguments, except ``trajectory``, which :meth:`step` grows and
    then makes that call again (and ``_threaded``, fixed at construction).
    """

    #: Noun for messages ("drop test").
    NAME = "simulation"
    #: The config the environments use when given none.
    DEFAULT_CONFIG = None
    #: Names of the state columns, for the non-finite-state error.
    STATE = ()
    #: Scenario knobs ``reset(options=...)`` may pin, and the constructor keyword of each one's range.
    KNOBS = ()
    KNOB_RANGES = {}
    #: Keys of ``info`` (SI), in the order of the ``sensed`` columns.
    INFO_KEYS = ()
    #: Columns of the recorded trajectory.
    RECORD = ()
    #: The type of the configs (:meth:`check_config`).
    CONFIG_TYPE = object
    #: Observation bounds (float32).
    OBS_LOW = np.zeros(0, np.float32)
    OBS_HIGH = np.zeros(0, np.float32)
    #: The step of every member (a single environment's, and a vector step in which no member restarts): the
    #: kernel's entry and its arguments, made at the first such step and again when the trajectory grows.
    _every_member_call = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # Once per class, from its own INFO_KEYS (a subclass may add keys).
        info_of = dict_of_values(cls.INFO_KEYS)
        info_of.__qualname__ = f"{cls.__qualname__}._info_of"
        cls._info_of = staticmethod(info_of)

    @classmethod
    def check_config(cls, config):
        """``config``, refused with a ``ValueError`` unless a :attr:`CONFIG_TYPE` (before anything reads it)."""
        if not isinstance(config, cls.CONFIG_TYPE):
            name = cls.CONFIG_TYPE.__name__
            raise ValueError(f"config must be {'an' if name[0] in 'AEIOU' else 'a'} {name}, got {config!r}")
        return config

    @classmethod
    def duration_steps_for(cls, config) -> int:
        """Steps of a full-length episode of ``config``."""
        return int(round(config.duration / config.time_step))

    def _setup(self, num_members, config, nominal, given_ranges, record, capacity, dt, max_substep):
        """The common arrays and the validated scenario ranges; the subclass calls it from ``__init__``."""
        check_count("num_members", num_members)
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
        self.record = check_flag("record", record)
        capacity = self.duration_steps + 1 if capacity is None else check_count("capacity", capacity)
        self.trajectory = np.zeros((capacity if record else 0, n, len(self.RECORD)))
        self.all_members = np.ones(n, dtype=np.bool_)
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

    def _kernel_call(self, mask: np.ndarray, fresh: bool) -> tuple:
        """``(kernel, arguments)``: the compiled step (serial or threaded, as :attr:`_threaded` says) and the
        arguments with which it advances each masked member one time step, unless ``fresh`` (a reset), then
        senses, rewards and terminates it, and returns how many have a non-finite state.  Apart from ``mask``
        and ``fresh``, the arguments are the simulator's own arrays and numbers, of fixed types."""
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
        options = check_options(options)
        draws = {knob: float(rng.uniform(*bounds)) for knob, bounds in self.ranges.items() if bounds is not None}
        episode = self._build(draws) if draws else self.nominal
        for key, value in options.items():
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
        self._run_kernel(mask, fresh=True)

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
            top = self.steps.item() if self.num_members == 1 else self.steps.max()
        else:
            # Only the stepped members record: an ended one about to restart must not double the buffer.
            top = self.steps.max(where=mask, initial=0)
        if self.record and top + 1 >= self.trajectory.shape[0]:
            grown = np.zeros((2 * self.trajectory.shape[0],) + self.trajectory.shape[1:])
            grown[: self.trajectory.shape[0]] = self.trajectory
            self.trajectory = grown
            self._every_member_call = None  # its arguments hold the old buffer
        if mask is not None:
            self._run_kernel(mask, fresh=False)
            return
        # Every member: the kernel's compiled entry with the arguments kept from the first such step, as all
        # of them are this simulator's own arrays, never rebound (their types fixed), rather than the dispatcher
        # choosing the compilation again from 18-20 arguments and the arguments gathered again (about 1 us).
        if self._every_member_call is None:
            kernel, arguments = self._kernel_call(self.all_members, False)
            self._every_member_call = compiled_entry(kernel, arguments), arguments
        entry, arguments = self._every_member_call
        if entry(*arguments):
            self._raise_non_finite(fresh=False)

    def _run_kernel(self, mask, fresh):
        # One compiled call a step, each chunk of members integrated then updated in it: one parallel region
        # (each costs the threads' wake-up, 90-210 us passive) and one dispatch of the arrays, not two.
        kernel, arguments = self._kernel_call(mask, fresh)
        if kernel(*arguments):
            self._raise_non_finite(fresh)

    def _raise_non_finite(self, fresh):
        bad = int(np.flatnonzero(self._bad)[0])
        named = ", ".join(f"{k}={v!r}" for k, v in zip(self.STATE, self.state[bad].tolist(), strict=True))
        raise FloatingPointError(
            f"{self.NAME} member {bad}: the integration produced a non-finite state ({named}) "
            f"at t={(self.steps[bad] + (not fresh)) * self.dt:.6g} s (the plant diverged, or a step needed more "
            f"than {integrate.MAX_SUBSTEPS} RK4 sub-steps); reset the environment"
        )

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_every_member_call"] = None  # machine code does not pickle; made again at the next step
        return state

    def metrics(self, i: int) -> dict:
        """Figures of merit of member ``i``'s episode so far (from the recorded trajectory)."""
        if not self.record:
            raise RuntimeError("this simulator does not record trajectories (record=False)")
        end = int(self.steps[i]) + 1
        # One gather of the member's rows: in the buffer each of its columns is strided by the batch's row (360 KB
        # at N = 4,096), and the metrics read each column several times (DropTest-v1: 388 us a member, 280 so).
        series = np.ascontiguousarray(self.trajectory[:end, i])
        return self._episode_metrics(i, np.arange(end) * self.dt, series)

    def info(self, i: int) -> dict:
        """The SI ``info`` of member ``i`` (:attr:`INFO_KEYS`)."""
        return self._info_of(self.sensed[i].tolist())
