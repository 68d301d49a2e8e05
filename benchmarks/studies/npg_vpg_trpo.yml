# NPG and VPG with their bundled hyperparameters against sb3-contrib's TRPO with rl-zoo3's settings.
title: NPG and VPG against TRPO
variants:
  npg: {algo: npg}
  vpg: {algo: vpg}
  trpo: {algo: trpo, hyperparams: benchmarks/conf/trpo.yml}
envs: [CartPole-v1, Pendulum-v1, LunarLander-v3, Hopper-v5]
seeds: [0, 1, 2]
budget: {CartPole-v1: 100000, Pendulum-v1: 100000, LunarLander-v3: 300000, Hopper-v5: 500000}
evaluation: {freq: 10000, episodes: 5}
reference: trpo
random_scores: {CartPole-v1: 25.0, Pendulum-v1: -1197.2, LunarLander-v3: -191.0, Hopper-v5: 17.0}  # benchmarks/random_scores.py, 100 episodes
headline: [vpg]
