# PPG with its constructor defaults (the paper's settings where SB3 has no equivalent) on LunarLander-v3.
title: PPG's constructor defaults on LunarLander-v3
variants:
  ppg_default: {algo: ppg, hyperparams: benchmarks/conf/ppg_defaults.yml}
envs: [LunarLander-v3]
seeds: [0, 1]
budget: 1000000
evaluation: {freq: 25000, episodes: 10}
reference: ppg_default
