# Residual SAC (agents.residual), the off-policy follow-up of residual_ppo.yml (see README "Agents"):
#   python -m agents.train --env gear_env/Retraction-v0 --algo sac --conf-file agents/hyperparams/residual_sac.yml
# `zero_init` zeroes the actor's mean layer (and makes its log-std a constant -1), so that the deterministic
# policy starts as the base controller exactly; `action_weight` is a small per-step pull toward zero correction.
# Neither entry meets its targets (README "Agents"): kept as the record of what was tried.

# Drop test: the default force_tracking base (margin 0.05), with the correction gated off by the stroke
# (full up to 94 % of the stroke, none from 98 %: near the stop only the base acts), the graded stroke barrier
# and the bottoming penalty of residual_ppo.yml, short episodes on the Monte-Carlo spread.
gear_env/DropTest-v0:
  residual: "dict(base='force_tracking', scale=0.1, features=True, zero_init=True, gate=dict(start=0.94, end=0.98), shaping=dict(stroke_limit=0.99, stroke_weight=0.2, action_weight=1e-5))"
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.999
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  target_entropy: -2.0
  policy_kwargs: "dict(net_arch=[128, 128])"
  env_kwargs:
    max_episode_steps: 450
    bottoming_penalty: 2.0
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]

# Retraction: as residual_td3.yml (tracking weight 10, peak penalty 50 above 0.92 of the path's peak, a per-step
# cost 0.02 past 0.97 of the nominal 7 s), with a fixed small entropy coefficient.
gear_env/Retraction-v0:
  residual: "dict(base='pid', scale=0.3, features=True, zero_init=True, shaping=dict(time_limit=0.97, time_weight=0.02, action_weight=1e-4))"
  n_envs: 16
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  buffer_size: 500000
  learning_starts: 10000
  batch_size: 256
  learning_rate: !!float 1e-4
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[256, 256])"
  env_kwargs:
    tracking_weight: 10.0
    peak_limit: 0.92
    uplock_bonus: 5.0
    peak_penalty: 50.0
    pitch_attitude_range: [0.0, 0.3490658503988659]
    load_factor_range: [0.8, 1.5]
    airspeed_range: [60.0, 100.0]
    hinge_friction_scale_range: [0.5, 2.0]
    supply_pressure_range: [18615844.69155458, 20684271.879505083]
