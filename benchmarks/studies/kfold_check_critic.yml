# KFoldPPO's fold critics trained like each entry's value head (layers, epochs, learning rate, minibatch size),
# K = 1, 2, 4 on CartPole-v1 and LunarLander-v3.
title: KFoldPPO with fold critics trained like the value head, CartPole-v1 and LunarLander-v3
variants:
  ppo_k1: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'"}, env_overrides: &value_head {CartPole-v1: {baseline_net_arch: "[64,64]", n_baseline_epochs: 20}, LunarLander-v3: {baseline_net_arch: "[64,64]", n_baseline_epochs: 4, baseline_learning_rate: 0.0003, baseline_batch_size: 64}}}
  ppo_m2_k2: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'"}, env_overrides: *value_head}
  ppo_m2_k4: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'"}, env_overrides: *value_head}
envs: [CartPole-v1, LunarLander-v3]
seeds: [0, 1, 2]
evaluation: {freq: 20000, episodes: 5}
report: {in: kfold_check}
