# PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) against PPO on MinAtar (Young and Tian, "MinAtar: An
# Atari-Inspired Testbed for Thorough and Reproducible Reinforcement Learning Experiments", 2019), pixel
# observations on a 10x10 grid where PPG's separate value training should pay, both with their bundled MinAtar
# entries, each set to the best trial of the tuning `minatar` (equal trial budgets) before this study runs. "Steps to
# threshold" counts the steps to PPO's final return.
title: PPG against PPO on MinAtar
variants:
  ppg: {algo: ppg}
  ppo: {algo: ppo}
envs: [MinAtar/Breakout-v1, MinAtar/SpaceInvaders-v1]
seeds: [0, 1, 2]
budget: 3000000
evaluation: {freq: 100000, episodes: 10}
reference: ppo
thresholds: reference
random_scores: {MinAtar/Breakout-v1: 0.4, MinAtar/SpaceInvaders-v1: 4.1}  # benchmarks/random_scores.py, 100 episodes
headline: [ppg]
