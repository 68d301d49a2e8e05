# TRPO's K-fold entry on MuJoCo with 8 envs x 256 steps per update, K = 1, 2, 4 (Method 2).
title: KFoldTRPO Method 2 on MuJoCo, 8 envs x 256 steps (K = 1, 2, 4)
variants:
  trpo_k1: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 256}}
  trpo_m2_k2: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 256}}
  trpo_m2_k4: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 256}}
envs: [Hopper-v5, Walker2d-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 20000, episodes: 5}
report: {in: kfold_check}
