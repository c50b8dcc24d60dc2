# Residual PPO (agents.residual): the policy's action is a correction, bounded by `residual.scale`, added to a
# classical controller designed on the nominal config (force_tracking for DropTest, pid for Retraction):
#   python -m agents.train --env gear_env/DropTest-v0 --algo ppo --conf-file agents/hyperparams/residual_ppo.yml
# (`residual` is this trainer's key, not rl-zoo3's.)  SB3's orthogonal init (action-net gain 0.01) makes the
# initial correction ~0, i.e. training starts from the base controller's benchmark numbers.

# Drop test (the best configuration found; it does NOT meet the Monte-Carlo target, see README "Agents"):
# short episodes (the peak ground force is over within ~0.3 s; 450 of the 1,500 steps) on the benchmark's
# Monte-Carlo spread; the validation still runs the benchmark's full episodes, every 100k steps (the best
# validated model came early: PPO drifted the policy toward touching the stop afterwards in every run).
# * base_kwargs margin 0.055 (force_tracking's gain, default 0.05): the base stays designed on the nominal drop
#   (2.392 W there, no bottoming), but ends the nominal stroke at 98.5 % instead of 98.9 %; on the default base
#   any correction that lowered the nominal peak touched the stop (100 % nominal bottoming in every run).
# * bottoming penalty 2 (default 1) and `shaping`, a training-only graded stroke barrier from 99 % of the
#   stroke: with only the one-time penalty the policy traded a slightly lower early peak for bottoming (26-40 %
#   of the Monte-Carlo drops); penalty 5 made it too conservative (nominal 2.7 W).
# * `features`: the policy also sees the base's action, its lift and mass estimates and its flat-force target
#   (agents.residual);
#   scale 0.1 (0.2-0.3 drifted further from the base).
gear_env/DropTest-v0:
  residual: "dict(base='force_tracking', scale=0.1, base_kwargs=dict(margin=0.055), features=True, shaping=dict(stroke_limit=0.99, stroke_weight=0.2))"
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
    bottoming_penalty: 2.0
    sink_rate_range: [2.4384, 3.6576]
    sprung_mass_scale_range: [0.85, 1.15]
    lift_ratio_range: [0.0, 1.0]
    friction_coefficient_range: [0.05, 0.15]
    extended_pressure_scale_range: [0.9, 1.1]

# Retraction: the PID's force error is the start-up transient and the saturated end near the up-lock;
# dense quadratic tracking reward, full episodes on the benchmark's Monte-Carlo spread.  Training reshapes two
# terms of the reward (the validation and the benchmark use the default env): the peak-load penalty's threshold
# moves from 1.1 to 0.90 of the path's peak and doubles (the PID peaks at 0.92 of it, at the up-lock; with the
# default, better tracking there raised the peak force above the PID's), and the up-lock bonus is 5 instead of 1
# (with 1 the policy slowed the retraction to 8.3 s, past the 7 s nominal time, to track the path better), and
# gamma is 0.999 (horizon ~10 s): at 0.995 the bonus at the up-lock is discounted to 3 % from the start.
gear_env/Retraction-v0:
  residual: "dict(base='pid', scale=0.3)"
  n_envs: 64
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 128
  batch_size: 1024
  n_epochs: 5
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: True
  sde_sample_freq: 4
  policy_kwargs: "dict(log_std_init=-2.5, ortho_init=True, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  env_kwargs:
    peak_limit: 0.90
    uplock_bonus: 5.0
    peak_penalty: 10.0
    pitch_attitude_range: [0.0, 0.3490658503988659]
    load_factor_range: [0.8, 1.5]
    airspeed_range: [60.0, 100.0]
    hinge_friction_scale_range: [0.5, 2.0]
    supply_pressure_range: [18615844.69155458, 20684271.879505083]
