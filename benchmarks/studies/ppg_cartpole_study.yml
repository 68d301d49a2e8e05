# PPG's bundled CartPole-v1 entry against the settings of "Planetary Lander Using Phasic Policy Gradient Algorithm".
title: PPG on CartPole-v1, bundled settings against the planetary-lander study's
variants:
  ppg: {algo: ppg}
  ppg_study: {algo: ppg, hyperparams: benchmarks/conf/ppg_cartpole_study.yml}
envs: [CartPole-v1]
seeds: [0, 1, 2]
budget: 100000
evaluation: {freq: 5000, episodes: 10}
reference: ppg
thresholds: {CartPole-v1: 475}
