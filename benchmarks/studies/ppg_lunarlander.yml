# Phasic Policy Gradient against SB3's PPO, each with its bundled (PPG) or rl-zoo3 (PPO) hyperparameters.
title: PPG against PPO on LunarLander-v3
variants:
  ppg: {algo: ppg}
  ppo: {algo: ppo}
envs: [LunarLander-v3]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 25000, episodes: 10}
reference: ppo
thresholds: {LunarLander-v3: 200}
