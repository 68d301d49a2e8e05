# The bundled K-fold entries (hyperparams/ppo_kfold.yml, trpo_kfold.yml, npg_kfold.yml) at K = 1 (the base
# algorithm) and K > 1, Method 2 (gradient averaging) and Method 1 (parameter averaging), on the entries' small tasks
# at their budgets. The K and method of each entry come from this study's second report (kfold_tuning.md); the
# entries were changed after some of these runs, as that report says.
title: K-fold entries at K = 1, 2, 4 on CartPole-v1, Pendulum-v1 and LunarLander-v3
variants:
  ppo_k1: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'"}, envs: [CartPole-v1, Pendulum-v1]}
  ppo_m2_k2: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'"}, envs: [CartPole-v1, Pendulum-v1]}
  ppo_m2_k4: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'"}, envs: [CartPole-v1, Pendulum-v1]}
  ppo_m1_k2: {algo: ppo_kfold, hyperparams: hyperparams/ppo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'parameters'"}, envs: [CartPole-v1, Pendulum-v1], env_overrides: {CartPole-v1: {baseline_net_arch: "[32,32]", n_baseline_epochs: 10}}}
  trpo_k1: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'"}}
  trpo_m2_k2: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'"}}
  trpo_m2_k4: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'"}}
  trpo_m1_k2: {algo: trpo_kfold, hyperparams: hyperparams/trpo_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'parameters'"}}
  npg_k1: {algo: npg_kfold, hyperparams: hyperparams/npg_kfold.yml, overrides: {n_folds: 1, fold_aggregation: "'gradient'"}}
  npg_m2_k2: {algo: npg_kfold, hyperparams: hyperparams/npg_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'gradient'"}}
  npg_m2_k4: {algo: npg_kfold, hyperparams: hyperparams/npg_kfold.yml, overrides: {n_folds: 4, fold_aggregation: "'gradient'"}}
  npg_m1_k2: {algo: npg_kfold, hyperparams: hyperparams/npg_kfold.yml, overrides: {n_folds: 2, fold_aggregation: "'parameters'"}}
envs: [CartPole-v1, Pendulum-v1, LunarLander-v3]
seeds: [0, 1, 2]
evaluation: {freq: 20000, episodes: 5}
reference: ppo_k1
thresholds: {CartPole-v1: 475, Pendulum-v1: -200, LunarLander-v3: 200}
report:
  - comparison
  - script: kfold_pick.py
    args: [--name, kfold_check, kfold_check_critic, kfold_check_mujoco, "kfold:npg", kfold_ppo]
