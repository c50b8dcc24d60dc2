# Residual TD3 (agents.residual): as residual_sac.yml, with TD3's deterministic actor (zeroed last layer) and
# OU (DropTest) / Gaussian (Retraction) action noise.  The Retraction entry trained the shipped policy
# agents/policies/Retraction_td3 (README "Agents": --seed 2 --timesteps 200000 --eval-freq 12500, the final model);
# the DropTest entry does not meet its targets.
#   python -m agents.train --env gear_env/DropTest-v0 --algo td3 --conf-file agents/hyperparams/residual_td3.yml

# Drop test: the default force_tracking base (margin 0.05), with the correction gated off by the stroke
# (full up to 94 % of the stroke, none from 98 %: near the stop only the base acts), the graded stroke barrier
# and the bottoming penalty of residual_ppo.yml, short episodes on the Monte-Carlo spread.
gear_env/DropTest-v0:
  residual: "dict(base='force_tracking', scale=0.1, features=True, zero_init=True, gate=dict(start=0.94, end=0.98), shaping=dict(stroke_limit=0.99, stroke_weight=0.2, action_weight=1e-5))"
  n_envs: 16
  n_timesteps: !!float 6e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  learning_rate: !!float 1e-4
  gamma: 0.999
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  noise_type: 'ornstein-uhlenbeck'
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[128, 128])"
  env_kwargs:
    max_episode_steps: 450
    bottoming_penalty: 2.0
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]

# Retraction: pid base, scale 0.3, with the base's action as a feature; tracking weight 10 (so that the force
# error, not the peak or the bonus, dominates the return); peak penalty 50 above 0.92 of the path's peak (the
# PID's own peak); a per-step cost 0.02 once the time exceeds 0.97 of the nominal 7 s (`time_limit`,
# observation 9), so that slowing down is not rewarded.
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
  noise_type: 'normal'
  noise_std: 0.05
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
