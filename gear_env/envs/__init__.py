"""Gymnasium environments of the landing gear.

``register_envs()`` registers ``gear_env/DropTest-v0``, ``gear_env/Retraction-v0``
and ``gear_env/Actuator-v0`` (idempotent); ``import gear_env`` calls it, so
``gym.make("gear_env:gear_env/DropTest-v0")`` works too.
"""

from gear_env.envs.actuator import ActuatorEnv, ActuatorSimulator, ActuatorVectorEnv
from gear_env.envs.drop_test import DropTestEnv, DropTestSimulator, DropTestVectorEnv
from gear_env.envs.retraction import RetractionEnv, RetractionSimulator, RetractionVectorEnv

DROP_TEST_ID = "gear_env/DropTest-v0"
RETRACTION_ID = "gear_env/Retraction-v0"
ACTUATOR_ID = "gear_env/Actuator-v0"

#: Registered id: (module, single env, vector env, max_episode_steps = the preset's duration in steps).
_ENVS = {
    DROP_TEST_ID: ("drop_test", "DropTestEnv", "DropTestVectorEnv", 1500),
    RETRACTION_ID: ("retraction", "RetractionEnv", "RetractionVectorEnv", 1200),  # 12 s at 10 ms
    ACTUATOR_ID: ("actuator", "ActuatorEnv", "ActuatorVectorEnv", 931),  # 8π s at 27 ms, shortened to fit
}

__all__ = [
    "ACTUATOR_ID",
    "DROP_TEST_ID",
    "RETRACTION_ID",
    "ActuatorEnv",
    "ActuatorSimulator",
    "ActuatorVectorEnv",
    "DropTestEnv",
    "DropTestSimulator",
    "DropTestVectorEnv",
    "RetractionEnv",
    "RetractionSimulator",
    "RetractionVectorEnv",
    "register_envs",
]


def register_envs() -> None:
    """Register the package's environments with Gymnasium; calling it again does nothing."""
    import gymnasium

    for env_id, (module, single, vector, steps) in _ENVS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point=f"gear_env.envs.{module}:{single}",
            vector_entry_point=f"gear_env.envs.{module}:{vector}",
            max_episode_steps=steps,
        )
