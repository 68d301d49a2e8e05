# K-fold benchmark, the TRPO setting of the K-fold baseline paper (Kota et al. arXiv 1701.00867): 50,000 steps per
# iteration, policy MLP 100-50(-25) with tanh, baseline MLP 32-32 fitted with Adam, K set per run
# (benchmarks/studies/kfold.yml: overrides n_folds / fold_aggregation).
# * Policy net: pi=[100, 50] with tanh (SB3 applies one activation to every hidden layer). The paper's third layer
#   (25 units, no nonlinearity) followed by the linear mean layer is a single linear map of rank at most 25, which is
#   more than the action dimension (3 or 6), so both nets represent the same functions; the training dynamics differ
#   somewhat (a natural-gradient step is only approximately invariant to the reparametrisation, with CG damping).
# * Baselines: the paper says 32-32 MLP trained with Adam. Our choices: tanh (the policy's activation, which SB3 and
#   the fold critics share; rllab's regressor defaulted to ReLU), lr 1e-3, 10 epochs of minibatches of 500. The same
#   critic serves as the fold critics (K > 1) and as the policy's own value head, which is the K = 1 baseline ("fit
#   after use", rllab's order) and bootstraps the return targets at the rollout cut.
# * gae_lambda 1 (the paper's Monte-Carlo return minus baseline), gamma 0.99 and target_kl 0.01 (rllab's step size);
#   sb3-contrib TRPO's defaults otherwise (cg_damping 0.1, 15 CG steps; rllab used other values).
# * Deviation in the step size: sb3-contrib TRPO averages the KL over the action dimensions as well as the states,
#   where rllab sums over dimensions, so target_kl 0.01 bounds the joint KL at act_dim x 0.01 (0.03 on Hopper, 0.06
#   on Walker2d and HalfCheetah). Measured in the K = 1 runs (train/kl_divergence_loss x act_dim, 19 updates x 3
#   seeds): mean joint KL per step 0.022 on Hopper, 0.037 on Walker2d, 0.035 on HalfCheetah, 2.2-3.7x rllab's 0.01.
# * Deviation: VecNormalize normalises observations (for the policy and the critics) and scales rewards, which the
#   paper's rllab setup did not do; with raw MuJoCo observations and returns of several hundred, small Adam critics
#   fit poorly. Evaluation returns are the raw, unnormalised ones.
# * Sampling: 8 envs x 6,250 steps = the paper's 50,000 steps per iteration. The batch forward passes of 8 envs make a
#   run 3.5x faster (4,700 against 1,350 steps/s on Walker2d-v5, measured); the batch has 7 more trajectory pieces
#   cut by the rollout boundary (they are bootstrapped by the value head, like the single cut with 1 env).
Walker2d-v5: &trpo
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=dict(pi=[100, 50], vf=[32, 32]), activation_fn=nn.Tanh)
  n_steps: 6250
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
