# rl-zoo3-format hyperparameters for sb3_pgx.VPG (key: vpg), vanilla policy gradient with a learned baseline.
# Same rollouts as our NPG entries (and rl-zoo3's TRPO ones); one Adam policy step per rollout
# (learning_rate), critic fitted with its own Adam (vf_learning_rate).

CartPole-v1:
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 128
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: !!float 3e-3
  n_critic_updates: 20

Acrobot-v1:
  normalize: true
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  learning_rate: !!float 3e-3

Pendulum-v1:
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  gamma: 0.9
  n_critic_updates: 15
  learning_rate: !!float 3e-3
  use_sde: true
  sde_sample_freq: 4

LunarLander-v3:
  n_envs: 2
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  n_steps: 512
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: !!float 3e-3
  n_critic_updates: 15

LunarLanderContinuous-v3:
  normalize: true
  n_envs: 2
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  n_steps: 1024
  learning_rate: !!float 1e-3
  n_critic_updates: 20

Hopper-v5: &mujoco
  normalize: true
  n_envs: 2
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  n_critic_updates: 20

Walker2d-v5:
  <<: *mujoco

HalfCheetah-v5:
  <<: *mujoco
