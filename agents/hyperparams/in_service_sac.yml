# Residual SAC on the in-service drop (issue "A benchmark that can tell controllers apart", part 5):
#   python -m agents.train --env gear_env/DropTest-v1 --algo sac --conf-file agents/hyperparams/in_service_sac.yml \
#       --seeds 0-4 --eval-freq 20000 --eval-size 256 --eval-suites in_service_nominal,in_service_monte_carlo --select return
# The base is metering_pin, the best classical law on the in-service Monte-Carlo suite as designed on v0 (it
# reads only the stroke, which the noise touches least); the policy adds a correction of at most 0.2 of the
# action range, sees the raw (noisy, late) observation and the base's action, and starts as the base exactly
# (zero_init).  The reward is the difference from the base alone on the same drop (base_difference), so that the
# return measures only what the correction changes.  Short episodes: the peak is over within ~0.3 s.
#
# Rule fixed before training (the shipped seed): the five seeds 0-4 are trained with these settings; each
# seed's best/ model is chosen by its validation return (--select return); the policy reported as "the" agent
# is the seed whose final in_service_monte_carlo validation return is the median of the five.
#
# member_seeds: spawn (added 2026-12-20, before the third run of these seeds): the earlier runs seeded member i
# of seed k with k + i (SB3's convention), so the five seeds shared all but one of their 16 scenario streams; their
# figures are in docs/agents/in-service.md.  The rule above is unchanged.
gear_env/DropTest-v1:
  member_seeds: spawn
  residual: "dict(base='metering_pin', scale=0.2, features=True, zero_init=True, shaping=dict(base_difference=1.0))"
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
