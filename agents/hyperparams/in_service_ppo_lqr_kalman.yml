# Residual PPO on lqr_kalman, the in-service drop's best classical law (issue "A benchmark that can tell
# controllers apart", part 5; the experiment docs/agents/in-service.md named next):
#   python -m agents.sweep --env gear_env/DropTest-v1 --algo ppo --conf-file agents/hyperparams/in_service_ppo_lqr_kalman.yml \
#       --seeds 0-4 --eval-freq 100000 --eval-size 256 --eval-suites in_service_nominal,in_service_monte_carlo \
#       --select return --out runs/sweep_DropTest-v1_ppo_lqr_kalman
# Everything but the base is in_service_ppo.yml's (as in_service_sac_lqr_kalman.yml is in_service_sac.yml's).
#
# Rules fixed before training: as in_service_sac_lqr_kalman.yml (seeds 0-4, best/ by validation return, the
# median seed by final in_service_monte_carlo validation return reported; the agent adds to its base if the 95 %
# bootstrap interval of its IQM normalized score on in_service_monte_carlo lies above lqr_kalman's score).
# member_seeds: spawn as in_service_sac_lqr_kalman.yml (independent scenario streams per seed; the first run's,
# with SB3's seed + i, are in docs/agents/in-service.md).
gear_env/DropTest-v1:
  member_seeds: spawn
  residual: "dict(base='lqr_kalman', scale=0.2, features=True, shaping=dict(base_difference=1.0))"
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
