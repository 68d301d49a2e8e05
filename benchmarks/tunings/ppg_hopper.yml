# PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) tuned on Hopper-v5 over its bundled MuJoCo entry (rl-zoo3's
# tuned PPO rollouts): the same sampler and trial budget as the MinAtar tuning of PPO and PPG, the result used for
# the three MuJoCo tasks. (PPO's MuJoCo entries are rl-zoo3's own, tuned by Optuna at the zoo.) PPG's cost per step
# is bounded, more loosely than the MinAtar tuning's ppg_capped (where the unbounded space's best trials ran 20 epochs
# on small minibatches at 14-23 times PPO's cost): at most 10 policy epochs (rl-zoo3's sampler draws up to 20), 4
# value epochs and 6 auxiliary epochs, minibatches of 32 samples and up (the zoo's Hopper entry has 32; the sampler
# draws from 4) and auxiliary minibatches of 256 and up.
#
# ppg searches that whole space; none of its trials learned to hop within 300k steps. ppg_phases searches only PPG's
# own keys (value epochs, policy iterations per auxiliary phase, auxiliary epochs and minibatch, beta_clone) and the
# network layout, with the rollouts, the optimiser and the network pinned to rl-zoo3's tuned PPO entry for Hopper (the
# -v4 entry of its hyperparams/ppo.yml, which PPO uses in the study ppg_mujoco), so that every trial sees PPO's data.
title: PPG on Hopper-v5
variants:
  ppg: {algo: ppg}
  ppg_phases:
    algo: ppg
    # rl-zoo3's Hopper entry: 512 steps, minibatches of 32, gamma 0.999, gae_lambda 0.99, its learning rate, entropy
    # coefficient, clipping, 5 epochs, max_grad_norm 0.7, two 256-unit ReLU layers per network
    bounds: {n_steps_pow: "9:9", batch_size_pow: "5:5", one_minus_gamma: "0.001:0.001",
             one_minus_gae_lambda: "0.01:0.01", learning_rate: "9.80828e-05:9.80828e-05",
             ent_coef: "0.00229519:0.00229519", clip_range: "0.2", n_epochs: "5", max_grad_norm: "0.7:0.7",
             net_arch: "medium", activation_fn: "relu"}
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
