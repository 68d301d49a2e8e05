# rl-zoo3-format hyperparameters for sb3_pgx.KFoldTRPO (key: trpo_kfold).
# rl-zoo3's TRPO entries (MuJoCo -v5 from -v4 where the zoo has no v5 entry) plus the K-fold keywords.
# Tuning of the K-fold keywords (issue 5): per task, K = 1 / 2 / 4 with Method 2 and K = 2 with Method 1, 3 seeds at
# the entry's budget (benchmarks/kfold_check.sh), ranked by mean - std of each run's last-3-evaluation mean
# (benchmarks/kfold_pick.py -> benchmarks/results/kfold_tuning.md); the pick is the best K > 1.
#   Tuned: CartPole-v1, Pendulum-v1, LunarLander-v3. Not tuned yet: the MuJoCo tasks (K = 2, Method 2, the seed's
#   32-32 baseline until their grid has run).
# CartPole-v1: Method 1 with K = 2 483.8 +- 23.0 (mean - std 460.8), above K = 1 453.3 +- 24.8 (428.5); Method 2
#   K = 2 438.2 +- 87.4, K = 4 469.9 +- 25.7. CPU time 1.4x K = 1's.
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
  n_folds: 2
  fold_aggregation: parameters
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
# Pendulum-v1: Method 2 with K = 4 -179.0 +- 10.1 (mean - std -189.1), above K = 1 -180.7 +- 12.0 (-192.7); Method 2
#   K = 2 -213.6 +- 5.4, Method 1 K = 2 -350.3 +- 68.6. CPU time 1.7x K = 1's.
Pendulum-v1:
  n_envs: 2
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 1024
  gamma: 0.9
  n_critic_updates: 15
  use_sde: true
  sde_sample_freq: 4
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
# LunarLander-v3: Method 2 with K = 4 87.7 +- 31.2 (mean - std 56.4), above K = 1 -50.1 +- 26.3 (-76.5); Method 2
#   K = 2 69.2 +- 172.4, Method 1 K = 2 -30.3 +- 96.6. CPU time 1.7x K = 1's. In 32% of K = 4's updates the 2 x 512
#   steps held fewer than 4 trajectories (contiguous folds, train/fold_fallback); 0% with K = 2. Far from solved at
#   this 200k budget.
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
  n_folds: 4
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
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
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
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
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
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  target_kl: 0.04
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
