# Residual PPO on the in-service drop (issue "A benchmark that can tell controllers apart", part 5):
#   python -m agents.train --env gear_env/DropTest-v1 --algo ppo --conf-file agents/hyperparams/in_service_ppo.yml \
#       --seeds 0-4 --eval-freq 100000 --eval-size 256 --eval-suites in_service_nominal,in_service_monte_carlo --select return
# The same base, correction bound, features and reward as in_service_sac.yml (metering_pin, 0.2, base_difference);
# SB3's orthogonal init (action-net gain 0.01) starts the correction near zero.
#
# Rule fixed before training (the shipped seed): as in_service_sac.yml, the seed of median final
# in_service_monte_carlo validation return among seeds 0-4, best/ chosen by the validation return.
# member_seeds: spawn as in_service_sac.yml (independent scenario streams per seed; the earlier runs', with
# SB3's seed + i, are in docs/agents/in-service.md).
gear_env/DropTest-v1:
  member_seeds: spawn
  residual: "dict(base='metering_pin', scale=0.2, features=True, shaping=dict(base_difference=1.0))"
  n_envs: 16
  n_timesteps: !!float 6e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 1024
  batch_size: 1024
  n_epochs: 5
  gamma: 0.999
  gae_lambda: 0.99
  learning_rate: lin_1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: True
  sde_sample_freq: 8
  policy_kwargs: "dict(log_std_init=-3.0, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[128, 128]))"
  env_kwargs:
    max_episode_steps: 450
    bottoming_penalty: 1.0
    bounce_penalty: 0.0
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]
    ambient_temperature_range: [233.15, 323.15]
    oil_deficit_fraction_range: [0.0, 0.05]
    valve_time_constant_range: [0.0015, 0.004]
    horizontal_speed_range: [55.0, 75.0]
