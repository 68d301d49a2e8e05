# rl-zoo3-format hyperparameters for sb3_pgx.KFoldTRPO (key: trpo_kfold).
# rl-zoo3's TRPO entries (MuJoCo -v5 from -v4 where the zoo has no v5 entry) plus the K-fold keywords.
# Tuning of the K-fold keywords: per task, K = 1 / 2 / 4 with Method 2 and K = 2 with Method 1, 3 seeds at
# the entry's budget (the kfold_check study, benchmarks/studies/kfold_check.yml), ranked by mean - std of each run's
# last-3-evaluation mean (benchmarks/kfold_pick.py -> benchmarks/results/kfold_tuning.md); the pick is the best K > 1.
#   All six tuned. The MuJoCo entries sample each update's 2,048 steps from 8 envs x 256 steps instead of the zoo's
#   2 x 1,024: with episodes of up to 1,000 steps, 2 x 1,024 steps can hold as few as 2-4 trajectory pieces, too few
#   to fold by trajectory; 8 envs give at least 8 for every K. Their grid (the kfold_check_mujoco study,
#   benchmarks/studies/kfold_check_mujoco.yml: python -m benchmarks run kfold_check_mujoco) ran K = 1 with the same
#   sampling and Method 2 only. Fold fallback 0% in all of its runs.
#   Method 1 runs were rerun after the fix of its optimiser state (each fold now starts from the same Adam state).
# CartPole-v1: Method 1 with K = 2 487.1 +- 9.1 (mean - std 478.0), above K = 1 453.3 +- 24.8 (428.5); Method 2
#   K = 2 438.2 +- 87.4, K = 4 469.9 +- 25.7. CPU time 1.4x K = 1's (first Method 1 runs; the reruns shared
#   2 cores with 3 other runs).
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
#   K = 2 -213.6 +- 5.4, Method 1 K = 2 -359.7 +- 31.4. CPU time 1.7x K = 1's.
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
#   K = 2 69.2 +- 172.4, Method 1 K = 2 18.8 +- 128.2. CPU time 1.7x K = 1's. In 32% of K = 4's updates the 2 x 512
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
# Hopper-v5: no K > 1 reached K = 1 (last 3 evals, 3 seeds x 1M steps): Method 2 K = 2 2721.6 +- 84.9 (mean - std
#   2636.7, picked), K = 4 2168.4 +- 849.1 (1319.3), K = 1 3403.6 +- 69.1 (3334.6). CPU time 1.16x K = 1's.
Hopper-v5:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 256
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
# Walker2d-v5: Method 2 with K = 4 3955.6 +- 560.4 (mean - std 3395.3), level with K = 1 4090.6 +- 740.2 (3350.4);
#   K = 2 3955.8 +- 713.7 (3242.0). CPU time 1.48x K = 1's.
Walker2d-v5:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 256
  gamma: 0.99
  gae_lambda: 0.95
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
# HalfCheetah-v5: no K > 1 reached K = 1: Method 2 K = 4 2249.3 +- 1119.5 (mean - std 1129.7, picked), K = 2
#   1573.3 +- 462.2 (1111.1), K = 1 3336.2 +- 1076.3 (2259.9). CPU time 1.67x K = 1's.
HalfCheetah-v5:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  batch_size: 128
  n_steps: 256
  gamma: 0.99
  gae_lambda: 0.95
  sub_sampling_factor: 1
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 0.001
  target_kl: 0.04
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
