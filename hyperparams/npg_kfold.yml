# rl-zoo3-format hyperparameters for sb3_pgx.KFoldNPG (key: npg_kfold).
# Our hyperparams/npg.yml entries plus the K-fold keywords; the MuJoCo -v5 entries are the K-fold paper's TNPG setting instead (below).
# Tuning of the K-fold keywords: per task, K = 1 / 2 / 4 with Method 2 and K = 2 with Method 1, 3 seeds at
# the entry's budget (the kfold_check study, benchmarks/studies/kfold_check.yml), ranked by mean - std of each run's
# last-3-evaluation mean (benchmarks/kfold_pick.py -> benchmarks/results/kfold_tuning.md); the pick is the best K > 1.
#   Tuned: all six tasks (the MuJoCo ones from the K-fold table grid, Method 2 only; see below).
#   Method 1 runs were rerun after the fix of its optimiser state (each fold now starts from the same Adam state).
# CartPole-v1: Method 2 with K = 4 500.0 +- 0.0, above K = 1 466.2 +- 47.8 (mean - std 418.5); Method 2 K = 2
#   461.3 +- 54.7, Method 1 K = 2 484.3 +- 22.2. CPU time 1.9x K = 1's.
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
#   K = 2 -219.6 +- 40.7, Method 1 K = 2 -175.6 +- 6.9. CPU time 1.7x K = 1's.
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
# LunarLander-v3: Method 2 with K = 2 83.1 +- 10.2 (mean - std 72.9), above K = 1 -10.3 +- 109.2 (-119.5); Method 2
#   K = 4 -14.8 +- 73.2, Method 1 K = 2 90.2 +- 60.9. CPU time 1.24x K = 1's. Far from solved at this 300k budget.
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
# MuJoCo tasks: the K-fold paper's TNPG setting (benchmarks/conf/kfold/npg_paper.yml: 5,000 steps per iteration from 8 envs,
#   policy 100-50 tanh, 32-32 Adam critics, Monte-Carlo returns, KL 0.01 per step), whose K sweep is the K-fold table
#   grid (the kfold study, benchmarks/studies/kfold.yml, 3 seeds x 1M steps; kfold_pick.py --name ... kfold:npg).
#   Not npg.yml's entries: their 2 x 1,024 steps per rollout hold 2-3 trajectory pieces late in training, too few for
#   K = 4 folds by trajectory.
#   At 1M steps, Hopper's K = 1 run of this setting reached 1760.0 +- 254.0 (last 3 evaluations), npg.yml's entry at
#   500k 1680.7 +- 307.3 (benchmarks/results/archive/npg_vpg_trpo.md).
# Hopper-v5: Method 2 with K = 4 2926.5 +- 300.8 (mean - std 2625.7), above K = 1 1760.0 +- 254.0 (1506.1); K = 2
#   2535.8 +- 522.2. CPU time 1.61x K = 1's.
Hopper-v5:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=dict(pi=[100, 50], vf=[32, 32]), activation_fn=nn.Tanh)
  n_steps: 625
  gamma: 0.99
  gae_lambda: 1.0
  step_mode: kl
  target_kl: 0.01
  cg_max_steps: 10
  learning_rate: 0.001
  n_critic_updates: 10
  batch_size: 100
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  baseline_learning_rate: 0.001
  n_baseline_epochs: 10
  baseline_batch_size: 100
# Walker2d-v5: Method 2 with K = 4 1659.8 +- 1118.0 (mean - std 541.8), below K = 1 2443.4 +- 1148.1 (1295.4); K = 2
#   1390.4 +- 968.0. CPU time 1.58x K = 1's. No K > 1 matched K = 1 here.
Walker2d-v5:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=dict(pi=[100, 50], vf=[32, 32]), activation_fn=nn.Tanh)
  n_steps: 625
  gamma: 0.99
  gae_lambda: 1.0
  step_mode: kl
  target_kl: 0.01
  cg_max_steps: 10
  learning_rate: 0.001
  n_critic_updates: 10
  batch_size: 100
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  baseline_learning_rate: 0.001
  n_baseline_epochs: 10
  baseline_batch_size: 100
# HalfCheetah-v5: Method 2 with K = 2 1740.1 +- 559.7 (mean - std 1180.4), below K = 1 1461.3 +- 145.9 (1315.4); K = 4
#   1681.8 +- 601.5. CPU time 1.25x K = 1's.
HalfCheetah-v5:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=dict(pi=[100, 50], vf=[32, 32]), activation_fn=nn.Tanh)
  n_steps: 625
  gamma: 0.99
  gae_lambda: 1.0
  step_mode: kl
  target_kl: 0.01
  cg_max_steps: 10
  learning_rate: 0.001
  n_critic_updates: 10
  batch_size: 100
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  baseline_learning_rate: 0.001
  n_baseline_epochs: 10
  baseline_batch_size: 100
