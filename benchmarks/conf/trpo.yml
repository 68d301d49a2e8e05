# sb3-contrib TRPO reference settings for the benchmarks: rl-zoo3 2.9.2's hyperparams/trpo.yml entries,
# with its -v4 MuJoCo entries reused unchanged for -v5 (the zoo has none for v5 and would fall back to defaults).
CartPole-v1:
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 512
  batch_size: 512
  cg_damping: 0.001
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: 0.001
  n_critic_updates: 20
Acrobot-v1:
  normalize: true
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 1024
Pendulum-v1:
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 1024
  gamma: 0.9
  n_critic_updates: 15
  use_sde: true
  sde_sample_freq: 4
LunarLander-v3:
  n_envs: 2
  n_timesteps: 200000.0
  policy: MlpPolicy
  n_steps: 512
  cg_damping: 0.01
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: 0.001
  n_critic_updates: 15
LunarLanderContinuous-v3:
  normalize: true
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 1024
  n_critic_updates: 20
Hopper-v5:
  normalize: true
  n_envs: 2
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
Walker2d-v5:
  normalize: true
  n_envs: 2
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
HalfCheetah-v5:
  normalize: true
  n_envs: 2
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  target_kl: 0.04
