# rl-zoo3-format hyperparameters for sb3_pgx.NPG (key: npg), truncated natural policy gradient.
# Rollout and critic settings follow rl-zoo3's TRPO entries for the same task (so NPG and TRPO see the same
# data). target_kl is NPG's own: it is the KL summed over action dimensions (the paper's quantity), and the
# step is always taken (no line search), so it is set per task; see benchmarks/results/archive/npg_vpg_trpo.md.
# reject_bad_steps=True (rllab's TNPG rule, not set here) took Hopper-v5 from 0.71x to 1.01x TRPO's final return at
# 500k steps (3 seeds; benchmarks/results/npg_hopper.md); it was not checked on the other tasks.

CartPole-v1:
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 512
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: !!float 1e-3
  n_critic_updates: 20
  target_kl: 0.02

Acrobot-v1:
  normalize: true
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  target_kl: 0.02

Pendulum-v1:
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  gamma: 0.9
  n_critic_updates: 15
  use_sde: true
  sde_sample_freq: 4
  target_kl: 0.02

LunarLander-v3:
  n_envs: 2
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  n_steps: 512
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: !!float 1e-3
  n_critic_updates: 15
  target_kl: 0.01

LunarLanderContinuous-v3:
  normalize: true
  n_envs: 2
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  n_steps: 1024
  n_critic_updates: 20
  target_kl: 0.02

Hopper-v5: &mujoco
  normalize: true
  n_envs: 2
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: !!float 1e-3
  target_kl: 0.02

Walker2d-v5:
  <<: *mujoco

HalfCheetah-v5:
  <<: *mujoco
  target_kl: 0.04
