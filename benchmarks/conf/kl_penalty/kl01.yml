# AdaptiveKLPPO benchmark, variant: AdaptiveKLPPO, pure penalty, kl_target 0.01.
# LunarLander-v3: rl-zoo3's tuned PPO rollout settings. MuJoCo: the PPO paper's settings (Schulman et al. 2017,
# Table 3: horizon 2048, Adam 3e-4, 10 epochs, minibatch 64, gamma 0.99, lambda 0.95; 64-64 tanh separate nets,
# which are SB3's PPO defaults), the setting under which the paper compared clipping with the adaptive penalty.
# Every variant shares these rollout settings; only the trust-region mechanism differs.
LunarLander-v3:
  n_envs: 16
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  ent_coef: 0.01
  kl_target: 0.01
Hopper-v5:
  normalize: true
  n_envs: 1
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  kl_target: 0.01
Walker2d-v5:
  normalize: true
  n_envs: 1
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  kl_target: 0.01
HalfCheetah-v5:
  normalize: true
  n_envs: 1
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  kl_target: 0.01
