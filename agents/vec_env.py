"""Stable-Baselines3 on a native Gymnasium vector environment.

SB3 does not take a ``gymnasium.vector.VectorEnv``: its ``VecEnv`` returns a
list of info dicts, resets finished members within the same step and puts
the last observation in ``info["terminal_observation"]``.  That is
Gymnasium's ``SAME_STEP`` autoreset, so :class:`SB3VecEnv` asks for that mode
and only re-packs what the vector environment returns; the whole batch is
still stepped in one call of the physics core.

Example::

    import gymnasium as gym
    from gymnasium.vector import AutoresetMode
    from stable_baselines3 import PPO
    from agents.vec_env import SB3VecEnv

    vec = gym.make_vec("gear_env/DropTest-v0", num_envs=16, autoreset_mode=AutoresetMode.SAME_STEP)
    model = PPO("MlpPolicy", SB3VecEnv(vec)).learn(10_000)
"""

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

#: How a seed ``k`` given to the ``VecEnv`` (``VecEnv.seed(k)``, as SB3 seeds a model's env) seeds the members:
#: ``"sb3"``, ``k + i`` for member ``i``, SB3's own convention (seeds ``k`` and ``k + 1`` then share all but one
#: member's stream); ``"spawn"``, independent streams for every ``(k, i)`` (:func:`spawned_seeds`).
MEMBER_SEEDS = ("sb3", "spawn")


def _member_info(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Member ``i``'s entries of a vector ``info``, as a single environment's: the keys its ``_key`` masks mark,
    nested dicts (``metrics``) alike, and no masks."""
    member = {}
    for key, values in info.items():
        mask = info.get(f"_{key}")
        if key.startswith("_") or (mask is not None and not mask[i]):
            continue
        member[key] = _member_info(values, i) if isinstance(values, dict) else values[i]
    return member


def _same_options(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two members' reset options are equal, array values (``reset_mask``) compared by content."""
    return a.keys() == b.keys() and all(np.array_equal(a[key], b[key]) for key in a)


def spawned_seeds(seed: int, num_members: int) -> list[int]:
    """Member ``i``'s seed for the run seed ``seed``: the state of the ``i``-th child of
    ``numpy.random.SeedSequence(seed)``, as a 63-bit integer (far from the benchmark's small suite seeds)."""
    children = np.random.SeedSequence(int(seed)).spawn(num_members)
    return [int(child.generate_state(1, np.uint64)[0] >> np.uint64(1)) for child in children]


class SB3VecEnv(VecEnv):
    """Present a ``SAME_STEP`` Gymnasium vector environment as an SB3 ``VecEnv``.

    Args:
        env: a ``gymnasium.vector.VectorEnv`` whose ``metadata["autoreset_mode"]``
            is ``AutoresetMode.SAME_STEP``.
        member_seeds: how a seed seeds the members (:data:`MEMBER_SEEDS`): ``"sb3"`` (default) or
            ``"spawn"``.

    Raises:
        ValueError: for any other autoreset mode (SB3 would learn from the
            wrong transitions under ``NEXT_STEP``), or an unknown ``member_seeds``.
    """

    def __init__(self, env: gym.vector.VectorEnv, member_seeds: str = "sb3"):
        mode = env.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(f"SB3VecEnv needs autoreset_mode=AutoresetMode.SAME_STEP, the vector env has {mode!r}")
        if member_seeds not in MEMBER_SEEDS:
            raise ValueError(f"member_seeds must be one of {MEMBER_SEEDS}, got {member_seeds!r}")
        self.env = env
        self.member_seeds = member_seeds
        self._actions: np.ndarray | None = None
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)

    def reset(self):
        # SB3 seeds member i with seed + i; a Gymnasium vector env does the same from one int.
        seed = self._seeds[0]
        if seed is not None and self.member_seeds == "spawn":
            seed = spawned_seeds(seed, self.num_envs)
        observations, info = self.env.reset(seed=seed, options=self._shared_options())
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = self._unbatch(info)
        return observations

    def _shared_options(self) -> dict[str, Any] | None:
        """The one options dict of the next reset (``set_options``): the vector environment takes one for every
        member, so members given different options are refused rather than all given member 0's.

        Raises:
            ValueError: the members' options differ.
        """
        first = self._options[0]
        differing = [i for i, options in enumerate(self._options) if not _same_options(options, first)]
        if differing:
            raise ValueError(
                f"set_options gave members {differing} options other than member 0's ({first!r}); the vector "
                "environment resets every member with one options dict"
            )
        return first or None

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        observations, rewards, terminated, truncated, info = self.env.step(self._actions)
        dones = np.logical_or(terminated, truncated)
        infos = self._unbatch(info)
        if dones.any():
            final_obs = info["final_obs"]
            final_infos = self._unbatch(info.get("final_info", {}))
            for i in np.flatnonzero(dones):
                infos[i].update(final_infos[i])
                infos[i]["terminal_observation"] = final_obs[i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return observations, np.asarray(rewards, dtype=np.float32), dones, infos

    def _unbatch(self, info: dict[str, Any]) -> list[dict[str, Any]]:
        """Gymnasium's dict of arrays (with ``_key`` masks) to SB3's list of dicts (``final_obs`` and
        ``final_info`` left to :meth:`step_wait`)."""
        entries = {key: values for key, values in info.items() if key not in ("final_obs", "final_info")}
        return [_member_info(entries, i) for i in range(self.num_envs)]

    def close(self) -> None:
        self.env.close()

    # The members are rows of one vector environment, not objects of their own: an attribute or a method is the
    # vector environment's, for the whole batch.

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        """The vector environment's attribute (for the whole batch), once per index.

        Raises:
            AttributeError: the vector environment has no attribute ``attr_name`` (SB3's ``has_attr`` reads this).
        """
        value = getattr(self.env, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        """Set the vector environment's attribute; ``ValueError`` for ``indices`` that leave members out (there
        is no attribute of one member to set)."""
        if len(set(self._get_indices(indices))) != self.num_envs:
            raise ValueError(f"set_attr({attr_name!r}) sets the vector environment's attribute for every member")
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        """The vector environment's method, called once for the whole batch; its result once per index (a
        batched result such as ``render``'s frames is not split by member)."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        frames = self.env.render()
        return list(frames) if frames is not None else [None] * self.num_envs
