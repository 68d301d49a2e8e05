# PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) tuned on Hopper-v5 over its bundled MuJoCo entry (rl-zoo3's
# tuned PPO rollouts): the same sampler and trial budget as the MinAtar tuning of PPO and PPG, the result used for
# the three MuJoCo tasks. (PPO's MuJoCo entries are rl-zoo3's own, tuned by Optuna at the zoo.) PPG's cost per step
# is bounded, more loosely than the MinAtar tuning's ppg_capped (where the unbounded space's best trials ran 20 epochs
# on small minibatches at 14-23 times PPO's cost): at most 10 policy epochs (rl-zoo3's sampler draws up to 20), 4
# value epochs and 6 auxiliary epochs, minibatches of 32 samples and up (the zoo's Hopper entry has 32; the sampler
# draws from 4) and auxiliary minibatches of 256 and up.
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
bounds:
  n_epochs: "1,5,10"
  n_value_epochs: "1,2,4"
  n_aux_epochs: "2,4,6"
  batch_size_pow: "5:10"
  aux_batch_size_pow: "8:11"
