# ACKTR (Wu et al., "Scalable trust-region method for deep reinforcement learning using Kronecker-factored
# approximation", NeurIPS 2017) with its bundled settings against SB3's A2C and PPO with rl-zoo3's settings (the -v4
# MuJoCo entries reused for -v5).
title: ACKTR against A2C and PPO
variants:
  acktr: {algo: acktr}
  a2c: {algo: a2c, hyperparams: benchmarks/conf/a2c.yml}
  ppo: {algo: ppo, hyperparams: benchmarks/conf/ppo.yml}
envs: [HalfCheetah-v5, LunarLander-v3]
seeds: [0, 1, 2]
budget: {HalfCheetah-v5: 500000, LunarLander-v3: 1000000}
evaluation: {freq: 20000, episodes: 5}
reference: ppo
thresholds: {HalfCheetah-v5: 1500, LunarLander-v3: 200}
random_scores: {HalfCheetah-v5: -277.8, LunarLander-v3: -191.0}  # benchmarks/random_scores.py, 100 episodes
references:
  zoo:
    source: "rl-zoo3's benchmark table (benchmark.md; LunarLander-v2 and HalfCheetah-v3, one agent evaluated)"
    scores: {LunarLander-v3: {ppo: [242.1, 31.8, 1000000]}, HalfCheetah-v5: {ppo: [5819, 664, 1000000]}}
headline: [acktr]
