# TNPG Method 2 of the K-fold baseline paper with rllab's step rule: a step that does not improve the surrogate or
# reaches KL 0.01 is undone (reject_bad_steps), and conjugate gradient is damped with rllab's 1e-5.
title: TNPG Method 2 with rllab's step rule (K = 1, 2, 4)
variants:
  npg_k1: {algo: npg_kfold, hyperparams: benchmarks/conf/kfold/npg_paper.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'", reject_bad_steps: "True", cg_damping: "1e-5"}}
  npg_m2_k2: {algo: npg_kfold, hyperparams: benchmarks/conf/kfold/npg_paper.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'", reject_bad_steps: "True", cg_damping: "1e-5"}}
  npg_m2_k4: {algo: npg_kfold, hyperparams: benchmarks/conf/kfold/npg_paper.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'", reject_bad_steps: "True", cg_damping: "1e-5"}}
envs: [Walker2d-v5, Hopper-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 50000, episodes: 5}
report: {in: kfold}
