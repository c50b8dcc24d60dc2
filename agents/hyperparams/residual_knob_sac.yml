# Residual SAC in knob mode (agents.residual): the margin-knob runs of the README's research log ("Agents").
#   python -m agents.train --env gear_env/DropTest-v0 --algo sac --conf-file agents/hyperparams/residual_knob_sac.yml \
#       --seed 0 --eval-freq 10000 --eval-size 1000 --eval-suites nominal,monte_carlo
# Seed 0's best/ model (90k steps) is the shipped `agent:sac` (agents/policies/DropTest_sac): it passes the
# DropTest targets by 0.08 %, and what it learned is a near-constant 4.5 % margin, which the law with that margin
# fixed matches (README, "Shipped policy: agent:sac for DropTest").
# The policy sets force_tracking's stroke margin each step, between 0 and 10 % of the stroke (a zero output is the
# law's own 5 %, so `zero_init` starts training from force_tracking exactly); it sees the raw observation and the
# law's features (last action, lift and mass estimates, flat-force target).  The reward is the difference from the
# law alone on the same drop (`base_difference`), so the return measures only what the margin changes; the bounce
# penalty is off (half of the drops bounce whatever the margin) and the bottoming penalty is 0.3 (the target allows
# as much bottoming as the best fixed orifice's).  gSDE explores with noise that is a smooth function of the state,
# drawn afresh every 450 steps (one episode: `train_freq`), instead of white noise on every step's margin, which
# a drop averages out; the gradient steps are the same number as the environment steps of one sub-env.
gear_env/DropTest-v0:
  residual: "dict(base='force_tracking', scale=0.1, features=True, zero_init=True, knob=dict(name='margin', low=0.0, high=0.1), shaping=dict(base_difference=1.0))"
  n_envs: 16
  n_timesteps: !!float 1.6e5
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
    bottoming_penalty: 0.3
    bounce_penalty: 0.0
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]
