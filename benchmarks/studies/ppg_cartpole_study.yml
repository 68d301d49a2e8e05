# PPG's bundled CartPole-v1 entry against the best trial of the 30-trial Optuna study it was tuned with
# (benchmarks/conf/ppg_cartpole_study.yml). The entry has since adopted that trial, so both variants now train the
# same settings: the study checks that they give the same results. The archived report of this study compared the
# previous entry (rl-zoo3's PPO rollouts) with the trial.
title: PPG on CartPole-v1, the bundled entry against the Optuna study's best trial (now the same settings)
variants:
  ppg: {algo: ppg}
  ppg_study: {algo: ppg, hyperparams: benchmarks/conf/ppg_cartpole_study.yml}
envs: [CartPole-v1]
seeds: [0, 1, 2]
budget: 100000
evaluation: {freq: 5000, episodes: 10}
reference: ppg
thresholds: {CartPole-v1: 475}
