"""Reinforcement-learning agents trained with Stable-Baselines3 on the gear_env environments.

* ``python -m agents.train`` (``gear-env-train``) trains PPO, SAC or TD3 from the rl-zoo3-format
  files in ``agents/hyperparams/`` on the native vector environment (:mod:`agents.vec_env`).
* :func:`load` returns an :class:`AgentPolicy`: ``predict(obs, deterministic=True)`` on raw
  (un-normalized, batched or single) environment observations; it applies the saved
  ``VecNormalize`` observation statistics itself.
* :func:`register_agents` makes trained agents ``agent:<algo>`` controllers of the benchmark
  (:data:`baselines.controller.AGENT_LOADERS`); ``python -m agents.evaluate`` ranks them next to
  the baselines.  The benchmark finds the shipped ones through this package's ``gear_env.controllers``
  entry point (:func:`agents.plugin.register`): ``baselines`` never imports ``agents``.
* :mod:`agents.residual`: residual RL, the policy's action a bounded correction to a classical
  controller (``--residual force_tracking``, or a ``residual`` key in the YAML such as
  ``agents/hyperparams/residual_ppo.yml``); the base and scale are recorded in ``train.json`` and
  :meth:`AgentPolicy.controller` rebuilds base + correction.

A policy directory (what ``agents.train`` writes under ``--out`` and ``--out/best``) holds
``model.zip`` (the SB3 model); a shipped one (``agents/policies/<Env>_<algo>/``, written by
``python -m agents.ship``) holds ``policy.pt`` instead, the acting part alone (:mod:`agents.export`).
Both hold ``vecnormalize.pkl`` (when trained with ``normalize``) and ``train.json`` (algorithm, env id and
kwargs, the training environment's observation calibration, the command, seed and validation
figures).  rl-zoo3 run folders (``logs/<algo>/<env>_<n>/``) load too.

``import agents`` is light (NumPy only); Stable-Baselines3 and torch are imported when a policy
is loaded.  ``import gear_env`` never imports this package.
"""

from agents.policy import (
    ALGOS,
    POLICY_DIR,
    AgentPolicy,
    algo_class,
    env_id_of,
    env_name,
    load,
    observation_adapter,
    policy_seeds,
    register_agents,
    shipped_agents,
    shipped_policies,
)

__all__ = [
    "ALGOS",
    "POLICY_DIR",
    "AgentPolicy",
    "algo_class",
    "env_id_of",
    "env_name",
    "load",
    "observation_adapter",
    "policy_seeds",
    "register_agents",
    "shipped_agents",
    "shipped_policies",
]
