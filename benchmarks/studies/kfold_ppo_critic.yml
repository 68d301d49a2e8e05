# KFoldPPO K = 2, 4 whose fold critics are trained like each entry's value head (its layers, epochs, learning rate
# and minibatch size), so that only the folds differ from K = 1 (the kfold_ppo runs).
title: KFoldPPO Method 2 with fold critics trained like the value head (K = 2, 4)
variants:
  ppo_m2_k2:
    algo: ppo_kfold
    hyperparams: hyperparams/ppo_kfold.yml
    overrides: {n_folds: 2, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 64}
    env_overrides: &value_head
      Walker2d-v5: {baseline_net_arch: "[64,64]", n_baseline_epochs: 20, baseline_learning_rate: 5.05041e-05, baseline_batch_size: 32}
      Hopper-v5: {baseline_net_arch: "[256,256]", n_baseline_epochs: 5, baseline_learning_rate: 9.80828e-05, baseline_batch_size: 32}
      HalfCheetah-v5: {baseline_net_arch: "[256,256]", n_baseline_epochs: 20, baseline_learning_rate: 2.0633e-05, baseline_batch_size: 64}
  ppo_m2_k4:
    algo: ppo_kfold
    hyperparams: hyperparams/ppo_kfold.yml
    overrides: {n_folds: 4, fold_aggregation: "'gradient'", n_envs: 8, n_steps: 64}
    env_overrides: *value_head
envs: [Walker2d-v5, Hopper-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 50000, episodes: 5}
report: {in: kfold}
