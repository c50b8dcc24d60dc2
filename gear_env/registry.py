"""The one registry of environment facts: :data:`ENVS`, :data:`VERSIONS` and :func:`spec`.

Each registered id is one :class:`EnvSpec`: its name, version, Gymnasium id, module
(``gear_env.envs.<module>``; by convention ``baselines.<module>`` holds its
controllers), single and vector classes and the fixed action of the speed
timing.  Its episode length, default preset and observation calibration are
read from the environment's own module, so they are written once, there.

Importing this module is light: the environment modules are imported only
when a method needs them.

An environment's versions share its name (``"DropTest"``: the controllers,
the benchmark's tables and the agents know it by that name) and its module;
:data:`ENVS` maps each name to its first version (``-v0``), :data:`VERSIONS`
every registered id to its spec.  A later version is a subclass of the
environment in the same module with its own default preset (an in-service
plant, say).

Adding an environment means one entry in :data:`VERSIONS` plus its own modules.
"""

import importlib
from dataclasses import dataclass

__all__ = ["ENVS", "VERSIONS", "EnvSpec", "spec"]


@dataclass(frozen=True)
class EnvSpec:
    """The facts of one environment.

    Attributes:
        name: ``"DropTest"``, ``"Retraction"``, ``"Actuator"``.
        id: the registered Gymnasium id, ``"gear_env/DropTest-v0"``.
        module: ``"drop_test"``: the environment is in ``gear_env.envs.<module>``
            and, by convention, its controllers in ``baselines.<module>``.
        single: the single environment's class name in that module.
        vector: the vector environment's class name in that module.
        speed_action: the fixed action that keeps an episode going for the
            whole speed timing (the retraction stalls at 0.3).
        version: the id's version number, ``0`` for ``-v0``.
    """

    name: str
    id: str
    module: str
    single: str
    vector: str
    speed_action: float
    version: int = 0

    @property
    def entry_point(self) -> str:
        """``"gear_env.envs.drop_test:DropTestEnv"``."""
        return f"gear_env.envs.{self.module}:{self.single}"

    @property
    def vector_entry_point(self) -> str:
        """``"gear_env.envs.drop_test:DropTestVectorEnv"``."""
        return f"gear_env.envs.{self.module}:{self.vector}"

    def env_module(self):
        """The imported ``gear_env.envs.<module>``."""
        return importlib.import_module(f"gear_env.envs.{self.module}")

    @property
    def env_class(self) -> type:
        """The single environment's class."""
        return getattr(self.env_module(), self.single)

    @property
    def vector_class(self) -> type:
        """The vector environment's class."""
        return getattr(self.env_module(), self.vector)

    @property
    def default_config(self):
        """The preset the environment uses when given none."""
        return self.env_class.Simulator.DEFAULT_CONFIG

    @property
    def observation_size(self) -> int:
        """The observation's width: a later version appends channels to an earlier one's, so a policy of
        the later one cannot act on the earlier one, and a controller of the earlier one reads the first."""
        return len(self.env_class.Simulator.OBS_LOW)

    @property
    def max_episode_steps(self) -> int:
        """Steps of a full-length episode of :attr:`default_config` (the registered ``max_episode_steps``)."""
        return self.env_class.Simulator.duration_steps_for(self.default_config)

    def probe(self, **kwargs):
        """A one-member vector environment made with ``kwargs``, to check them before a long run (close it when
        done); ``ValueError`` naming them where the environment does not take them."""
        import gymnasium as gym

        try:
            return gym.make_vec(self.id, num_envs=1, vectorization_mode="vector_entry_point", **kwargs)
        except TypeError as error:
            raise ValueError(f"env_kwargs {kwargs!r} are not arguments of {self.id}: {error}") from error

    def observation_scales(self, config=None, **kwargs) -> dict:
        """The environment's fixed sensor calibration, in SI: ``gear_env.envs.<module>.observation_scales``.

        ``config`` defaults to :attr:`default_config`; ``kwargs`` go to the module's function.
        """
        return self.env_module().observation_scales(self.default_config if config is None else config, **kwargs)


#: Every registered id, in registration order.
VERSIONS: dict[str, EnvSpec] = {
    s.id: s
    for s in (
        EnvSpec("DropTest", "gear_env/DropTest-v0", "drop_test", "DropTestEnv", "DropTestVectorEnv", 0.0),
        EnvSpec(
            "DropTest",
            "gear_env/DropTest-v1",
            "drop_test",
            "DropTestInServiceEnv",
            "DropTestInServiceVectorEnv",
            0.0,
            version=1,
        ),
        EnvSpec("Retraction", "gear_env/Retraction-v0", "retraction", "RetractionEnv", "RetractionVectorEnv", 0.3),
        EnvSpec("Actuator", "gear_env/Actuator-v0", "actuator", "ActuatorEnv", "ActuatorVectorEnv", 0.5),
        EnvSpec(
            "Retraction",
            "gear_env/Retraction-v1",
            "retraction",
            "RetractionInServiceEnv",
            "RetractionInServiceVectorEnv",
            0.3,
            version=1,
        ),
    )
}

#: Every environment, keyed by name: its first version.
ENVS: dict[str, EnvSpec] = {s.name: s for s in VERSIONS.values() if s.version == 0}


def spec(name_or_id: str) -> EnvSpec:
    """The :class:`EnvSpec` of a name (``"DropTest"``: its ``-v0``) or registered id (``"gear_env/DropTest-v1"``)."""
    if name_or_id in ENVS:
        return ENVS[name_or_id]
    if name_or_id in VERSIONS:
        return VERSIONS[name_or_id]
    known = ", ".join(f"{env.name} ({env.id})" for env in VERSIONS.values())
    raise ValueError(f"unknown environment {name_or_id!r}; known: {known}")
