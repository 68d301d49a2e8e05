# rl-zoo3-format hyperparameters for sb3_pgx.KFoldNPG (key: npg_kfold).
# our hyperparams/npg.yml entries (MuJoCo -v5 from -v4 where the zoo has no v5 entry) plus the K-fold keywords.
# Tuning of the K-fold keywords (issue 5): per task, K = 1 / 2 / 4 with Method 2 and K = 2 with Method 1, 3 seeds at
# the entry's budget (benchmarks/kfold_check.sh), ranked by mean - std of each run's last-3-evaluation mean
# (benchmarks/kfold_pick.py -> benchmarks/results/kfold_tuning.md); the pick is the best K > 1.
#   Tuned: CartPole-v1, Pendulum-v1. Not tuned yet: LunarLander-v3 and the MuJoCo tasks (K = 2, Method 2, the seed's
#   32-32 baseline until their grids have run).
# CartPole-v1: Method 2 with K = 4 500.0 +- 0.0, above K = 1 466.2 +- 47.8 (mean - std 418.5); Method 2 K = 2
#   461.3 +- 54.7, Method 1 K = 2 472.0 +- 8.6. CPU time 1.9x K = 1's.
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
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
# Pendulum-v1: Method 2 with K = 4 -161.8 +- 5.9 (mean - std -167.7), above K = 1 -190.8 +- 38.3 (-229.2); Method 2
#   K = 2 -219.6 +- 40.7, Method 1 K = 2 -198.4 +- 47.9. CPU time 1.7x K = 1's.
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
  n_folds: 4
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
