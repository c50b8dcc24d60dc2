"""Residual RL: the agent's action is a bounded correction to a classical controller.

The executed action is ``clip(base(obs) + scale · clip(policy(obs), -1, 1), -1, 1)`` with ``base`` a
classical controller of :mod:`baselines` (``force_tracking`` for DropTest, ``pid`` for Retraction)
designed, as the benchmark designs it, on the environment's nominal configuration and sensor
calibration.  The policy still sees the raw observation (so ``VecNormalize``, the observation
calibration and :func:`agents.observation_adapter` work unchanged); the base controller is
stateful (estimators, integrators) and is reset per sub-environment on autoreset.

* :class:`ResidualVecEnv` is the training side: an SB3 ``VecEnvWrapper`` placed directly on
  :class:`agents.vec_env.SB3VecEnv` (under ``VecMonitor`` / ``VecNormalize``, so the base sees raw
  observations), computing the base action from the last raw observation every step.
* :class:`ResidualController` is the deployment side: the benchmark controller
  :meth:`agents.AgentPolicy.controller` returns for a policy whose ``train.json`` has a
  ``"residual"`` entry (``{"base": name, "scale": s, "base_kwargs": {...}}``).

Both go through :func:`residual_action`, the same arithmetic, so a trained policy reproduces its
training-time actions exactly, and a zero correction reproduces the base controller exactly.  With a
``knob`` (:func:`residual_spec`) the policy sets one of the base's gains instead and the base's action is
executed; both sides then let the policy act first, on the same features, so the same holds.

With ``features`` (``"features": true`` in the spec) the policy also sees what the base controller
knows and a memoryless policy cannot (:func:`base_features`): the base's action and, for
``force_tracking`` and the laws built on it, its lift and sprung-mass estimates (latched from the
accelerometer before contact and from the load once the strut carries it) and its flat-force target
(from the sprung speed, which needs the tire load's rate).  The observation is then the raw one with
these appended (``obs_dim + k``); :func:`agents.observation_adapter` applies to the raw part only.  With
``raw=False`` the policy sees the ``k`` features alone.
"""

import copy

import numpy as np

from baselines.controller import Controller, make_controller
from gear_env import registry

__all__ = [
    "BaseTwin",
    "base_design_config",
    "ResidualController",
    "ResidualVecEnv",
    "knob_values",
    "make_base",
    "residual_action",
    "residual_spec",
    "stroke_gate",
    "zero_correction",
]

#: The classical controller a residual policy of each environment corrects by default (the base every
#: ``agents/hyperparams/residual_*.yml`` entry uses; Actuator has no entry yet), by registry name
#: (:data:`gear_env.registry.ENVS`): written here once, checked against the registry and the baselines'
#: controllers by the tests.
DEFAULT_BASE = {"DropTest": "force_tracking", "Retraction": "pid", "Actuator": "pid"}


def residual_spec(
    base: str,
    scale: float,
    base_kwargs: dict | None = None,
    features: bool = False,
    shaping: dict | None = None,
    gate: dict | None = None,
    zero_init: bool = False,
    knob: dict | None = None,
    raw: bool = True,
) -> dict:
    """The ``train.json`` entry of a residual policy (JSON-able).

    ``shaping`` is training-only reward shaping of :class:`ResidualVecEnv` (recorded, not used when
    acting): ``{"stroke_limit": s, "stroke_weight": w}`` subtracts ``w·max(0, obs[0] − s)/(1 − s)``
    every step, a graded barrier before DropTest's one-time bottoming penalty (``obs[0]`` is the
    stroke over the maximum stroke); ``{"action_weight": w}`` subtracts ``w·mean(correction²)`` every
    step (a pull toward the base controller); ``{"time_limit": t, "time_weight": w}`` subtracts ``w``
    every step whose observation ``obs[time_column]`` (default 9: Retraction's time over its nominal
    time) exceeds ``t`` (so that a slower retraction is not rewarded); ``{"base_difference": w}`` subtracts ``w ×``
    the reward the base controller alone earns on the same step of the same scenario (:class:`BaseTwin`), so that
    the return measures what the correction changes (the optimum is the same: the base's rewards do not depend on
    the agent's actions).

    ``gate`` (``{"start": a, "end": b}``, used when acting too) scales the correction by
    ``clip((b − obs[0]) / (b − a), 0, 1)``: 1 up to the stroke fraction ``a``, 0 from ``b`` on, so that
    near DropTest's stop the base controller acts alone (:func:`stroke_gate`).  ``zero_init`` (training
    only) zeroes the policy's output layer so that training starts from a zero correction
    (:func:`zero_correction`).

    ``knob`` (``{"name": gain, "low": a, "high": b}``, used when acting too) makes the policy set one of the
    base controller's gains instead of correcting its action: each step the base acts with
    ``gain = a + (b − a)·(c + 1)/2`` per member, ``c`` the clipped correction (:func:`knob_values`), and its
    action is the one executed.  A zero correction is the midpoint, so with the base's own value there it
    reproduces the base exactly.  ``scale`` and ``gate`` do not apply (there is no additive correction).

    ``raw=False`` (with ``features``) shows the policy the base's features alone, not the raw observation: its
    output then changes within a drop only as the base's estimates do, and gSDE's exploration becomes a
    perturbation per drop rather than per step (for a knob that should be set by how hard the drop is).
    """
    scale = float(scale)
    if not 0.0 < scale <= 2.0:
        raise ValueError(f"residual scale must be in (0, 2], got {scale!r}")
    spec = {"base": str(base), "scale": scale, "base_kwargs": dict(base_kwargs or {})}
    if features:
        spec["features"] = True
    if shaping:
        unknown = set(shaping) - set(SHAPING_KEYS)
        if unknown:
            raise ValueError(f"unknown shaping keys {sorted(unknown)}")
        spec["shaping"] = {k: float(v) for k, v in shaping.items()}
    if gate:
        if set(gate) != {"start", "end"} or not float(gate["start"]) < float(gate["end"]):
            raise ValueError(f"gate must be {{'start': a, 'end': b}} with a < b, got {gate!r}")
        spec["gate"] = {k: float(v) for k, v in gate.items()}
    if zero_init:
        spec["zero_init"] = True
    if not raw:
        if not features:
            raise ValueError("raw=False leaves the policy nothing to see without features=True")
        spec["raw"] = False
    if knob:
        if set(knob) != {"name", "low", "high"} or not float(knob["low"]) < float(knob["high"]):
            raise ValueError(f"knob must be {{'name': gain, 'low': a, 'high': b}} with a < b, got {knob!r}")
        if gate:
            raise ValueError("a knob sets a gain of the base; a gate scales an additive correction: not both")
        spec["knob"] = {"name": str(knob["name"]), "low": float(knob["low"]), "high": float(knob["high"])}
    return spec


#: The training-only reward shaping terms of :class:`ResidualVecEnv` (see :func:`residual_spec`).
SHAPING_KEYS = (
    "stroke_limit",
    "stroke_weight",
    "action_weight",
    "time_limit",
    "time_weight",
    "time_column",
    "base_difference",
)


def stroke_gate(obs, gate: dict | None) -> np.ndarray | None:
    """``(N, 1)`` factor ``clip((end − obs[:, 0]) / (end − start), 0, 1)`` of the correction (``None``: no gate)."""
    if not gate:
        return None
    stroke = np.asarray(obs, dtype=np.float64)[:, :1]
    return np.clip((gate["end"] - stroke) / (gate["end"] - gate["start"]), 0.0, 1.0)


def zero_correction(model, log_std: float = -1.0) -> None:
    """Zero the output layer of an SB3 model's actor (the deterministic correction is then 0 everywhere).

    SAC: ``actor.mu`` zeroed and ``actor.log_std`` made the constant ``log_std``; TD3: the actor's last
    linear layer zeroed (and copied to the target actor); PPO: ``action_net`` zeroed.
    """
    import torch as th

    policy = model.policy
    with th.no_grad():
        if hasattr(policy, "actor") and hasattr(policy.actor, "mu"):
            mu = policy.actor.mu
            linear = [m for m in mu.modules() if isinstance(m, th.nn.Linear)][-1]
            linear.weight.zero_()
            linear.bias.zero_()
            if isinstance(getattr(policy.actor, "log_std", None), th.nn.Linear):
                policy.actor.log_std.weight.zero_()
                policy.actor.log_std.bias.fill_(float(log_std))
            if getattr(policy, "actor_target", None) is not None:
                policy.actor_target.load_state_dict(policy.actor.state_dict())
        elif hasattr(policy, "action_net"):
            policy.action_net.weight.zero_()
            policy.action_net.bias.zero_()
        else:
            raise TypeError(f"zero_correction: unknown policy {type(policy).__name__}")


def num_features(base: Controller) -> int:
    """How many entries :func:`base_features` appends for ``base``."""
    return 4 if callable(getattr(base, "flat_force", None)) else 1  # force_tracking and the laws built on it


def base_features(base: Controller, base_action: np.ndarray) -> np.ndarray:
    """``(N, k)`` float32: the base's action, and force_tracking's lift-ratio and sprung-mass estimates
    (mass as ``estimate / nominal − 1``) and its last flat ground-force target (in nominal weights: how hard
    the drop is, from its energy and the stroke left), all order one."""
    columns = [np.asarray(base_action, dtype=np.float64).reshape(len(base_action), -1)[:, :1]]
    if num_features(base) == 4:
        weight = base.config.drop.weight
        columns.append(np.nan_to_num(base.lift_estimate, nan=0.0)[:, None])
        columns.append((base.mass_estimate / base.sprung_mass - 1.0)[:, None])
        columns.append((base.flat_force_target / weight)[:, None])
    return np.concatenate(columns, axis=1).astype(np.float32)


def _shadow(base: Controller) -> Controller:
    """A copy of ``base`` with its own state arrays (to act on terminal observations without touching ``base``)."""
    twin = copy.copy(base)
    for key, value in base.state_arrays().items():
        setattr(twin, key, value.copy())
    return twin


def base_design_config(env: str, config):
    """The config a residual policy's base controller is designed on, for the environment ``env`` (a name or a
    registered id) running ``config``.

    As the benchmark designs the controllers its in-service suites run (``Suite.design_config``): a later
    version's own default preset (the in-service drop of ``gear_env/DropTest-v1``) gets the controllers designed
    on the ``-v0`` default preset (the laboratory drop), the base the trained policy corrects when the benchmark
    scores it.  Any other config (and any config of a name, which is its ``-v0``) is designed on itself.
    """
    version = registry.spec(env)
    if version.version > 0 and config == version.default_config:
        return registry.ENVS[version.name].default_config
    return config


def make_base(env: str, spec: dict, config, **calibration) -> Controller:
    """The base controller of ``spec`` for ``env`` (a name or a registered id) running ``config``, designed as the
    benchmark designs it (:func:`base_design_config`) with the sensor ``calibration``."""
    design = base_design_config(env, config)
    kwargs = dict(spec.get("base_kwargs") or {})
    return make_controller(registry.spec(env).name, spec["base"], design, **calibration, **kwargs)


def knob_values(knob: dict, correction) -> np.ndarray:
    """``(N,)`` values ``low + (high − low)·(c + 1)/2`` of the base's gain for the corrections ``c`` (clipped)."""
    correction = np.asarray(correction, dtype=np.float64)
    c = np.clip(correction.reshape(len(correction), -1)[:, 0], -1.0, 1.0)
    return knob["low"] + (knob["high"] - knob["low"]) * 0.5 * (c + 1.0)


def set_knob(base: Controller, knob: dict, correction) -> None:
    """Give ``base`` the gain values of ``correction`` (:func:`knob_values`), one per member."""
    if not hasattr(base, knob["name"]):
        raise AttributeError(f"{base.name} has no gain {knob['name']!r} to set")
    setattr(base, knob["name"], knob_values(knob, correction))


def residual_action(base_action, correction, scale: float, gate=None) -> np.ndarray:
    """``clip(base + scale · gate · clip(correction, -1, 1), -1, 1)`` as float32, batched ``(N, act_dim)``
    (``gate``: ``None`` or the :func:`stroke_gate` factor)."""
    base_action = np.asarray(base_action, dtype=np.float64)
    correction = np.clip(np.asarray(correction, dtype=np.float64).reshape(base_action.shape), -1.0, 1.0)
    if gate is not None:
        correction = correction * gate
    return np.clip(base_action + float(scale) * correction, -1.0, 1.0).astype(np.float32)


class ResidualController(Controller):
    """``base`` plus ``scale ×`` a policy's correction: a benchmark controller.

    Args:
        base: the classical controller (its state is this controller's state).
        policy: ``obs_batch (float32) -> correction batch``; e.g. :meth:`agents.AgentPolicy.correction`.
        scale: the correction's bound (in action units).
        name: the leaderboard name (``agent:<algo>``).
        adapt: ``raw obs -> obs`` the policy was trained with (:func:`agents.observation_adapter`), or ``None``.
        features: append :func:`base_features` to the policy's observation.
        raw: the policy sees the raw observation (``False``: the features alone, see :func:`residual_spec`).
        gate: the :func:`stroke_gate` of the correction, or ``None``.
        knob: the policy sets this gain of the base instead (:func:`residual_spec`), or ``None``.  The
            policy then acts first, on features of the base's state before it acts (and its last action).
        obs_dim: the raw observation's width the policy was trained on (default the base's); the base reads
            its own first channels of it.
    """

    def __init__(
        self,
        base: Controller,
        policy,
        scale: float,
        name: str,
        adapt=None,
        features: bool = False,
        gate=None,
        knob=None,
        raw: bool = True,
        obs_dim: int | None = None,
    ):
        super().__init__(base.config)
        self.raw = bool(raw)
        self.gate = dict(gate) if gate else None
        self.knob = dict(knob) if knob else None
        self.base = base
        self.policy = policy
        self.scale = float(scale)
        self.name = name
        self.adapt = adapt
        self.features = bool(features)
        self.env_name = base.env_name
        self.obs_dim = base.obs_dim if obs_dim is None else int(obs_dim)
        self.act_dim = base.act_dim

    def reset(self, num_envs: int | None = None) -> None:
        super().reset(num_envs)
        self.base.reset(num_envs)

    def reset_envs(self, mask: np.ndarray) -> None:
        super().reset_envs(mask)
        self.base.reset_envs(mask)

    def _reset_state(self, n):
        self._s_last_action = np.zeros((n, self.act_dim))

    def _seen(self, obs, base_action):
        features = base_features(self.base, base_action) if self.features else None
        if not self.raw:
            return features
        seen = np.asarray(self.adapt(obs) if self.adapt is not None else obs, dtype=np.float32)
        return seen if features is None else np.concatenate([seen, features], axis=1)

    def _act(self, obs):
        if self.knob:
            set_knob(self.base, self.knob, self.policy(self._seen(obs, self._s_last_action)))
            self._s_last_action = np.asarray(self.base.act(obs), dtype=np.float64)
            return self._s_last_action.astype(np.float32)
        base_action = self.base.act(obs)
        correction = self.policy(self._seen(obs, base_action))
        return residual_action(base_action, correction, self.scale, stroke_gate(obs, self.gate))


class BaseTwin:
    """The base controller alone on the scenarios of another vector env's members, stepped in lockstep with it.

    Training-only (``shaping={"base_difference": w}``): a second simulator core whose member ``i`` is started
    on the episode the agent's member ``i`` starts (the core's ``configs[i]``, the drawn scenario itself, so no
    random stream has to stay aligned), driven by its own copy of the base controller, and stopped when it
    terminates.  :meth:`step` returns its members' rewards of the step (0 once stopped).

    Args:
        core: a fresh simulator core of the same environment and size (``vector_env.core``), not stepped by
            anyone else.
        base: a base controller of its own (not the one acting in the agent's env: it is stateful).
    """

    def __init__(self, core, base: Controller):
        self.core = core
        self.base = base
        self.alive = np.zeros(core.num_members, dtype=bool)
        self._obs = None

    def restart(self, mask: np.ndarray, episodes) -> None:
        """Start the masked members on ``episodes`` (the agent's members' new episodes, in order)."""
        mask = np.asarray(mask, dtype=bool)
        self.core.reset_members(mask, list(episodes))
        if mask.all():
            self.base.reset(self.core.num_members)
        else:
            self.base.reset_envs(mask)
        self.alive |= mask
        self._obs = self.core.obs.copy()

    def step(self) -> np.ndarray:
        """Advance the living members one step under the base's actions; their rewards (0 for the others)."""
        base_action = np.asarray(self.base.act(self._obs), dtype=np.float64)
        # Through residual_action with no correction: the rounding of the agent's executed actions.
        actions = residual_action(base_action, np.zeros_like(base_action), 1.0).astype(np.float64).reshape(-1)
        alive = self.alive.copy()
        self.core.set_command(actions, alive)
        self.core.step(alive)
        rewards = np.where(alive, self.core.reward, 0.0).astype(np.float32)  # rounded as SB3VecEnv's rewards
        self.alive &= ~self.core.terminated
        self._obs = self.core.obs.copy()
        return rewards


def _vec_env_wrapper():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    return VecEnvWrapper


class ResidualVecEnv(_vec_env_wrapper()):
    """An SB3 vector env whose actions are corrections to ``base``'s (see the module docs).

    Must wrap the raw-observation env (:class:`agents.vec_env.SB3VecEnv`), below any
    ``VecNormalize``.  The base acts once on every observation, when it is returned (so that its
    action can be observed with ``features``); ``infos[i]["base_action"]`` is the base's action of
    the step.  With ``features``, terminal observations get theirs from a copy of the base.  With
    ``shaping["base_difference"]`` it needs ``twin``, a :class:`BaseTwin` on a core of its own; the agent's
    core is ``venv.env.core`` (:class:`agents.vec_env.SB3VecEnv` on a gear_env vector env).
    """

    def __init__(
        self,
        venv,
        base: Controller,
        scale: float,
        features: bool = False,
        shaping: dict | None = None,
        gate=None,
        twin: BaseTwin | None = None,
        knob=None,
        raw: bool = True,
    ):
        self.base = base
        self.raw = bool(raw)
        self.twin = twin
        self.knob = dict(knob) if knob else None
        self.gate = dict(gate) if gate else None
        self.scale = float(scale)
        self.features = bool(features)
        self.shaping = dict(shaping or {})
        if self.shaping.get("base_difference") and twin is None:
            raise ValueError("shaping 'base_difference' needs a BaseTwin (twin=...)")
        space = venv.observation_space
        if self.features:
            from gymnasium import spaces

            base.reset(1)
            k = num_features(base)
            low, high = np.full(k, -10.0, dtype=np.float32), np.full(k, 10.0, dtype=np.float32)
            if self.raw:
                low, high = np.concatenate([space.low, low]), np.concatenate([space.high, high])
            space = spaces.Box(low, high, dtype=np.float32)
        super().__init__(venv, observation_space=space)
        self._base_action = None
        self._raw_obs = None
        self._last_action = None

    def _observe(self, obs, base=None):
        """The policy's observation of raw ``obs`` and the base's action on it (with a knob: its last action,
        the base acting only once the policy has set the gain, in :meth:`step_async`)."""
        base = self.base if base is None else base
        action = self._last_action if self.knob else base.act(obs)
        if not self.features:
            return obs, action
        features = base_features(base, action)
        return (np.concatenate([obs, features], axis=1) if self.raw else features), action

    def _episodes(self, index):
        return [self.venv.env.core.configs[i] for i in index]

    def reset(self):
        obs = np.asarray(self.venv.reset())
        self.base.reset(self.num_envs)
        self._last_action = np.zeros((self.num_envs, self.base.act_dim))
        if self.twin is not None:
            self.twin.restart(np.ones(self.num_envs, dtype=bool), self._episodes(range(self.num_envs)))
        self._raw_obs = obs
        out, self._base_action = self._observe(obs)
        return out

    def step_async(self, actions: np.ndarray) -> None:
        self._correction = np.clip(np.asarray(actions, dtype=np.float64).reshape(self._base_action.shape), -1, 1)
        if self.knob:
            set_knob(self.base, self.knob, actions)
            executed = self.base.act(self._raw_obs)
            self._last_action = np.asarray(executed, dtype=np.float64)
        else:
            executed = residual_action(self._base_action, actions, self.scale, stroke_gate(self._raw_obs, self.gate))
        self._taken = self._base_action if not self.knob else executed
        self.venv.step_async(executed)
        self._twin_rewards = self.twin.step() if self.twin is not None else None

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        obs = np.asarray(obs)
        for i, info in enumerate(infos):
            info["base_action"] = self._taken[i]
        dones = np.asarray(dones, dtype=bool)
        final = obs
        if dones.any():
            final = obs.copy()
            for i in np.flatnonzero(dones):
                final[i] = infos[i]["terminal_observation"]
        if self.shaping:
            limit = self.shaping.get("stroke_limit", 1.0)
            excess = np.maximum(final[:, 0].astype(np.float64) - limit, 0.0) / max(1.0 - limit, 1e-6)
            penalty = self.shaping.get("stroke_weight", 0.0) * excess
            penalty = penalty + self.shaping.get("action_weight", 0.0) * np.mean(self._correction**2, axis=1)
            if "time_limit" in self.shaping:
                late = final[:, int(self.shaping.get("time_column", 9))] > self.shaping["time_limit"]
                penalty = penalty + self.shaping.get("time_weight", 0.0) * late
            if self._twin_rewards is not None:
                penalty = penalty + self.shaping.get("base_difference", 0.0) * self._twin_rewards
            rewards = (rewards - penalty).astype(np.float32)
        if dones.any():
            if self.features:
                terminal, _ = self._observe(final, _shadow(self.base))
                for i in np.flatnonzero(dones):
                    infos[i]["terminal_observation"] = terminal[i]
            self.base.reset_envs(dones)
            self._last_action[dones] = 0.0
            if self.twin is not None:  # SAME_STEP: the agent's members already hold their next episodes
                self.twin.restart(dones, self._episodes(np.flatnonzero(dones)))
        self._raw_obs = obs
        out, self._base_action = self._observe(obs)
        return out, rewards, dones, infos
