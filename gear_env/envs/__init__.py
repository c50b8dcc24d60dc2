"""Gymnasium environments of the landing gear.

``register_envs()`` registers ``gear_env/DropTest-v0`` (idempotent); ``import
gear_env`` calls it, so ``gym.make("gear_env:gear_env/DropTest-v0")`` works too.
"""

from gear_env.envs.drop_test import DropTestEnv, DropTestSimulator, DropTestVectorEnv

DROP_TEST_ID = "gear_env/DropTest-v0"

__all__ = ["DROP_TEST_ID", "DropTestEnv", "DropTestSimulator", "DropTestVectorEnv", "register_envs"]


def register_envs() -> None:
    """Register the package's environments with Gymnasium; calling it again does nothing."""
    import gymnasium

    if DROP_TEST_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=DROP_TEST_ID,
        entry_point="gear_env.envs.drop_test:DropTestEnv",
        vector_entry_point="gear_env.envs.drop_test:DropTestVectorEnv",
        max_episode_steps=1500,
    )
