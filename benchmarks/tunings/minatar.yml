# PPO and PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) tuned for MinAtar (Young and Tian, "MinAtar: An
# Atari-Inspired Testbed for Thorough and Reproducible Reinforcement Learning Experiments", 2019) at equal trial
# budgets, over their bundled entries (MinAtar's baseline network, which the sampled net_arch and activation refine).
# PPG's search space is rl-zoo3's PPO space plus its phase keys and its network layout (arch). Tuned on Breakout
# only, so that the entries it gives can be used on every game.
title: PPO and PPG on MinAtar Breakout-v1 at equal trial budgets
variants:
  ppo: {algo: ppo}
  ppg: {algo: ppg}
envs: [MinAtar/Breakout-v1]
trials: 20
budget: 500000
evaluations: 5
eval_episodes: 10
sampler: tpe
pruner: median
workers: 2
heartbeat: 60
