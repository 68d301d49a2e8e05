# KFoldPPO, K = 1, 2, 4, with the bundled MuJoCo entries' 512 steps per update collected as 8 envs x 64 steps, so
# that every rollout holds 8 trajectory pieces to split into folds.
title: KFoldPPO Method 2, 8 envs x 64 steps (K = 1, 2, 4)
variants:
  ppo_k1: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 64}}
  ppo_m2_k2: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 64}}
  ppo_m2_k4: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 64}}
envs: [Walker2d-v5, Hopper-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 50000, episodes: 5}
report: {in: kfold}
