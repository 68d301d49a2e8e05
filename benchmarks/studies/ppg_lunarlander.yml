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
references:
  zoo:
    source: "rl-zoo3's benchmark table (benchmark.md; LunarLander-v2, one agent evaluated)"
    scores: {LunarLander-v3: {ppo: [242.1, 31.8, 1000000]}}
