# The K-fold baseline paper's three tables (Kota, Mishra, Srinivasa et al., "A K-Fold Method for Baseline
# Estimation in Policy Gradient Algorithms", arXiv 1701.00867): TRPO Method 1 and Method 2 with 50,000 steps per
# iteration, TNPG Method 2 with 5,000, K = 1 / 2 / 4; and KFoldPPO with 8 envs x 512 steps (not in the paper; the
# bundled entries now take 8 x 64, which the kfold_ppo study runs).
# K = 1 is the same run for both TRPO tables. The tables also show the runs of the studies reported in this one
# (kfold_npg_rllab, kfold_ppo, kfold_ppo_critic).
title: K-fold baselines, the paper's tables rebuilt (TRPO, TNPG and KFoldPPO, K = 1, 2, 4)
variants:
  trpo_k1: {algo: trpo_kfold, hyperparams: benchmarks/conf/kfold/trpo_paper.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'"}}
  trpo_m2_k2: {algo: trpo_kfold, hyperparams: benchmarks/conf/kfold/trpo_paper.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'"}}
  trpo_m2_k4: {algo: trpo_kfold, hyperparams: benchmarks/conf/kfold/trpo_paper.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'"}}
  trpo_m1_k2: {algo: trpo_kfold, hyperparams: benchmarks/conf/kfold/trpo_paper.yml, overrides: {n_folds: 2, fold_aggregation: "'parameters'"}}
  trpo_m1_k4: {algo: trpo_kfold, hyperparams: benchmarks/conf/kfold/trpo_paper.yml, overrides: {n_folds: 4, fold_aggregation: "'parameters'"}}
  npg_k1: {algo: npg_kfold, hyperparams: benchmarks/conf/kfold/npg_paper.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'"}}
  npg_m2_k2: {algo: npg_kfold, hyperparams: benchmarks/conf/kfold/npg_paper.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'"}}
  npg_m2_k4: {algo: npg_kfold, hyperparams: benchmarks/conf/kfold/npg_paper.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'"}}
  ppo_k1: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 512}}
  ppo_m2_k2: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 512}}
  ppo_m2_k4: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 512}}
envs: [Walker2d-v5, Hopper-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 50000, episodes: 5}
report: {script: kfold_tables.py, args: [--name, kfold]}
references:
  # mean ± std of the final returns, for K = 1, 2, 4 (rllab's MuJoCo tasks of 2016; the budget is not stated)
  trpo_m1:
    source: 'Kota, Mishra, Srinivasa et al., "A K-Fold Method for Baseline Estimation in Policy Gradient Algorithms" (arXiv 1701.00867), table of Method 1 (parameter averaging) with TRPO and data size of 50,000'
    Walker: [[911.0, 681.0], [1015.7, 327.3], [938.7, 462.1]]
    Hopper: [[727.7, 242.6], [723.7, 190.5], [721.4, 149.5]]
    Cheetah: [[1595.1, 404.4], [1528.5, 406.6], [1383.8, 356.1]]
  trpo_m2:
    source: 'Kota, Mishra, Srinivasa et al., "A K-Fold Method for Baseline Estimation in Policy Gradient Algorithms" (arXiv 1701.00867), table of Method 2 (gradient averaging) with TRPO and data size of 50,000'
    Walker: [[911.0, 681.0], [1035.0, 491.1], [1092.8, 401.2]]
    Hopper: [[727.7, 242.6], [786.0, 171.1], [847.7, 274.0]]
    Cheetah: [[1595.1, 404.4], [1664.1, 337.1], [1676.1, 333.4]]
  npg_m2:
    source: 'Kota, Mishra, Srinivasa et al., "A K-Fold Method for Baseline Estimation in Policy Gradient Algorithms" (arXiv 1701.00867), table of Method 2 with TNPG and data size of 5,000'
    Walker: [[299.4, 154.0], [316.6, 164.6], [336.7, 91.9]]
    Hopper: [[331.4, 42.6], [317.3, 29.5], [344.7, 31.9]]
    Cheetah: [[609.5, 215.3], [445.9, 228.8], [445.9, 181.9]]
