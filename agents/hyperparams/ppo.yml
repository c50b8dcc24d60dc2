# PPO hyperparameters in rl-zoo3's format: one entry per environment id.  The same file drives
#   python -m agents.train --env gear_env/DropTest-v0 --algo ppo
#   python -m rl_zoo3.train --gym-packages gear_env --env gear_env/DropTest-v0 --algo ppo --conf-file agents/hyperparams/ppo.yml
# (agents.train steps the native vector env; rl-zoo3 builds a DummyVecEnv of single envs: same transitions).
#
# All three tasks have one continuous action in [-1, 1] and order-one observations; VecNormalize
# (obs + reward, with the algorithm's gamma, as rl-zoo3 sets it) puts the small rewards on a scale the
# value function learns well.  gSDE gives temporally correlated exploration, which matters at these
# control rates (white noise on a 1 ms valve command is filtered away by the 2 ms valve lag).

# Drop test: 1,500 steps of 1 ms; the reward is only the rises of the running peak ground force
# (+ one-time bottoming / bounce penalties), so credit must reach back ~100-300 steps from the
# peak to the valve commands that caused it: gamma 0.999 (horizon ~1,000 steps), lambda 0.98.
# Trained on the benchmark's Monte-Carlo spread (sink 8-12 ft/s, mass +-15 %, lift 0-1, friction,
# preload), which contains the nominal and FAR 25 drops.
gear_env/DropTest-v0: &drop_test
  n_envs: 16
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 512
  batch_size: 512
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: True
  sde_sample_freq: 8
  policy_kwargs: "dict(log_std_init=-2.0, ortho_init=False, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[128, 128]))"
  env_kwargs:
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]

# Retraction: 1,200 steps of 10 ms, dense quadratic force-tracking reward over the 7 s path plus the
# peak-load penalty and the up-lock bonus: gamma 0.995 (horizon ~2 s of the path).
# No scenario ranges in env_kwargs: this entry (and Retraction-v1's, below) trains on its version's preset
# alone, not on the benchmark's monte_carlo spread (MONTE_CARLO_RANGES, baselines/benchmark/retraction.py),
# which the residual entries (residual_ppo.yml, residual_sac.yml, residual_td3.yml) give as ranges.
gear_env/Retraction-v0: &retraction
  n_envs: 16
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: True
  sde_sample_freq: 4
  policy_kwargs: "dict(log_std_init=-2.0, ortho_init=False, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# Actuator: 931 steps of ~27 ms, dense quadratic tracking reward; the reference preview is in the
# observation, so a short horizon suffices: gamma 0.99.
gear_env/Actuator-v0:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: True
  sde_sample_freq: 4
  policy_kwargs: "dict(log_std_init=-2.0, ortho_init=False, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# The in-service versions (MODEL.md sections 8-9): the same settings; DropTest-v1 trains on the benchmark's
# in_service_monte_carlo spread (the v0 spread and the day, the servicing, the valve lag, the forward speed).
gear_env/DropTest-v1:
  <<: *drop_test
  env_kwargs:
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]
    ambient_temperature_range: [233.15, 323.15]
    oil_deficit_fraction_range: [0.0, 0.05]
    valve_time_constant_range: [0.0015, 0.004]
    horizontal_speed_range: [55.0, 75.0]
gear_env/Retraction-v1: *retraction
