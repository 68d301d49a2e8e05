# PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) against PPO on MuJoCo: PPO with rl-zoo3's tuned entries
# (its -v4 entries reused for -v5), PPG with its bundled entries, which take the same rollouts, optimiser and network.
title: PPG against PPO on MuJoCo
variants:
  ppg: {algo: ppg}
  ppo: {algo: ppo, hyperparams: benchmarks/conf/ppo.yml}
envs: [Hopper-v5, Walker2d-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 1000000
evaluation: {freq: 20000, episodes: 5}
reference: ppo
thresholds: reference
random_scores: {Hopper-v5: 17.0, Walker2d-v5: 1.9, HalfCheetah-v5: -277.8}  # benchmarks/random_scores.py, 100 episodes
headline: [ppg]
