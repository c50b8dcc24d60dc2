# Residual SAC on lqr_kalman, the in-service drop's best classical law (issue "A benchmark that can tell
# controllers apart", part 5; the experiment docs/agents/in-service.md named next):
#   python -m agents.sweep --env gear_env/DropTest-v1 --algo sac --conf-file agents/hyperparams/in_service_sac_lqr_kalman.yml \
#       --seeds 0-4 --eval-freq 20000 --eval-size 256 --eval-suites in_service_nominal,in_service_monte_carlo \
#       --select return --out runs/sweep_DropTest-v1_sac_lqr_kalman
# Everything but the base is in_service_sac.yml's, so that the base alone changes: lqr_kalman (94.0 IQM points
# on in_service_monte_carlo, 6 below the per-drop optimum) instead of metering_pin (30.0).  The policy adds a
# correction of at most 0.2 of the action range to lqr_kalman's action, sees the raw observation and the base's
# action, starts as the base exactly (zero_init), and is rewarded by its difference from the base alone on the
# same drop (base_difference).
#
# Rules fixed before training: the five seeds 0-4 with these settings; each seed's best/ model chosen by its
# validation return (--select return); the policy reported is the seed whose final in_service_monte_carlo
# validation return is the median of the five.  The agent adds to its base if the 95 % bootstrap interval of
# its IQM normalized score on in_service_monte_carlo lies above lqr_kalman's score.
#
# member_seeds: spawn (added 2026-12-20, before the second run of these seeds): the first run seeded member i of
# seed k with k + i (SB3's convention), so the five seeds shared all but one of their 16 scenario streams; its
# figures are in docs/agents/in-service.md.  The rules above are unchanged.
gear_env/DropTest-v1:
  member_seeds: spawn
  residual: "dict(base='lqr_kalman', scale=0.2, features=True, zero_init=True, shaping=dict(base_difference=1.0))"
  n_envs: 16
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.999
  tau: 0.005
  train_freq: [450, 'step']
  gradient_steps: 450
  ent_coef: 'auto'
  target_entropy: -2.0
  use_sde: True
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-2.0)"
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
