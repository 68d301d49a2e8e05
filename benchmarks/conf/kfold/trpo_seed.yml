# K-fold benchmark (issue 5), the seed's TRPO setting (seed 002, Kota et al. arXiv 1701.00867): 50,000 steps per
# iteration, policy MLP 100-50(-25) with tanh, baseline MLP 32-32 fitted with Adam, K set per run
# (benchmarks/kfold.sh: --params n_folds / fold_aggregation).
# * Policy net: pi=[100, 50] with tanh. The seed's third layer (25 units, no nonlinearity) followed by the linear
#   mean layer is one linear map of rank <= 25 >= the action dimension, so it spans the same functions; and a
#   natural-gradient step is invariant (to first order) to such a reparametrisation.
# * Baselines: every critic is the seed's 32-32 tanh MLP trained with Adam (lr 1e-3, 10 epochs of minibatches of 500):
#   the fold critics (K > 1) and the policy's own value head, which is the K = 1 baseline ("fit after use", rllab's
#   order) and bootstraps the return targets at the rollout cut.
# * gae_lambda 1 (the paper's Monte-Carlo return minus baseline), gamma 0.99 and KL step 0.01 (rllab's defaults);
#   sb3-contrib TRPO defaults otherwise. Observations and rewards normalised (VecNormalize), which rllab's baselines
#   did internally for their targets.
Walker2d-v5: &trpo
  normalize: true
  n_envs: 1
  n_timesteps: 1000000.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=dict(pi=[100, 50], vf=[32, 32]), activation_fn=nn.Tanh)
  n_steps: 50000
  gamma: 0.99
  gae_lambda: 1.0
  target_kl: 0.01
  learning_rate: 0.001
  n_critic_updates: 10
  batch_size: 500
  n_folds: 1
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  baseline_learning_rate: 0.001
  n_baseline_epochs: 10
  baseline_batch_size: 500
Hopper-v5: *trpo
HalfCheetah-v5: *trpo
