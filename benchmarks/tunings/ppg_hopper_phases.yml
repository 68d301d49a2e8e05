# PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) on Hopper-v5 with only its own keys searched: the rollouts,
# the optimiser and the network are pinned to rl-zoo3's tuned PPO entry for Hopper (the -v4 entry of its
# hyperparams/ppo.yml, which PPO uses in the study ppg_mujoco), so that every trial sees PPO's data and the search
# spends its budget on the phases (value epochs, policy iterations per auxiliary phase, auxiliary epochs and
# minibatch, beta_clone) and the network layout. The whole-space tuning ppg_hopper found no trial that learned to hop
# within 300k steps. The same trial budget as ppg_hopper: 20 trials of 300k steps, 2 workers.
title: PPG's phase settings on Hopper-v5 over rl-zoo3's PPO entry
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
  # rl-zoo3's Hopper entry: 512 steps, minibatches of 32, gamma 0.999, gae_lambda 0.99, its learning rate, entropy
  # coefficient, clipping, 5 epochs, max_grad_norm 0.7, two 256-unit ReLU layers per network
  n_steps_pow: "9:9"
  batch_size_pow: "5:5"
  one_minus_gamma: "0.001:0.001"
  one_minus_gae_lambda: "0.01:0.01"
  learning_rate: "9.80828e-05:9.80828e-05"
  ent_coef: "0.00229519:0.00229519"
  clip_range: "0.2"
  n_epochs: "5"
  max_grad_norm: "0.7:0.7"
  net_arch: "medium"
  activation_fn: "relu"
  # PPG's own keys, with its cost per step bounded as in ppg_hopper
  n_value_epochs: "1,2,4"
  n_aux_epochs: "2,4,6"
  aux_batch_size_pow: "8:11"
