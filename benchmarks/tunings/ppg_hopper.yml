# PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) tuned on Hopper-v5 over its bundled MuJoCo entry (rl-zoo3's
# tuned PPO rollouts): the same sampler and trial budget as the MinAtar tuning of PPO and PPG, the result used for
# the three MuJoCo tasks. (PPO's MuJoCo entries are rl-zoo3's own, tuned by Optuna at the zoo.)
title: PPG on Hopper-v5
variants:
  ppg: {algo: ppg}
envs: [Hopper-v5]
trials: 20
budget: 300000
evaluations: 5
eval_episodes: 5
sampler: tpe
pruner: median
workers: 2
heartbeat: 60
