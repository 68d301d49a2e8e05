# rl-zoo3-format hyperparameters for sb3_pgx.KFoldNPG (key: npg_kfold).
# our hyperparams/npg.yml entries (MuJoCo -v5 from -v4 where the zoo has no v5 entry) plus K = 2 folds with the paper's Method 2
# (gradient averaging) and the seed's 32-32 baseline. Not tuned yet: the K-fold benchmark grid is pending.
CartPole-v1:
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 512
  batch_size: 512
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: 0.001
  n_critic_updates: 20
  target_kl: 0.02
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
Pendulum-v1:
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 1024
  gamma: 0.9
  n_critic_updates: 15
  use_sde: true
  sde_sample_freq: 4
  target_kl: 0.02
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
LunarLander-v3:
  n_envs: 2
  n_timesteps: 300000.0
  policy: MlpPolicy
  n_steps: 512
  gae_lambda: 0.98
  gamma: 0.99
  learning_rate: 0.001
  n_critic_updates: 15
  target_kl: 0.01
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
Hopper-v5:
  normalize: true
  n_envs: 2
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  target_kl: 0.02
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
Walker2d-v5:
  normalize: true
  n_envs: 2
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  target_kl: 0.02
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
HalfCheetah-v5:
  normalize: true
  n_envs: 2
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 1024
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  target_kl: 0.04
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
