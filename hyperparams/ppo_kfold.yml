# rl-zoo3-format hyperparameters for sb3_pgx.KFoldPPO (key: ppo_kfold).
# rl-zoo3's tuned PPO entries (MuJoCo -v5 from -v4 where the zoo has no v5 entry) plus K = 2 folds with the paper's Method 2
# (gradient averaging) and the seed's 32-32 baseline. Not tuned yet: the K-fold benchmark grid is pending.
CartPole-v1:
  n_envs: 8
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 32
  batch_size: 256
  gae_lambda: 0.8
  gamma: 0.98
  n_epochs: 20
  ent_coef: 0.0
  learning_rate: lin_0.001
  clip_range: lin_0.2
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
Pendulum-v1:
  n_envs: 4
  n_timesteps: 100000.0
  policy: MlpPolicy
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 0.001
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
LunarLander-v3:
  n_envs: 16
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  ent_coef: 0.01
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
Hopper-v5:
  normalize: true
  n_envs: 1
  policy: MlpPolicy
  n_timesteps: 1000000.0
  batch_size: 32
  n_steps: 512
  gamma: 0.999
  learning_rate: 9.80828e-05
  ent_coef: 0.00229519
  clip_range: 0.2
  n_epochs: 5
  gae_lambda: 0.99
  max_grad_norm: 0.7
  vf_coef: 0.835671
  policy_kwargs: dict( log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]) )
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
Walker2d-v5:
  normalize: true
  n_envs: 1
  policy: MlpPolicy
  n_timesteps: 1000000.0
  batch_size: 32
  n_steps: 512
  gamma: 0.99
  learning_rate: 5.05041e-05
  ent_coef: 0.000585045
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.95
  max_grad_norm: 1
  vf_coef: 0.871923
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
HalfCheetah-v5:
  normalize: true
  n_envs: 1
  policy: MlpPolicy
  n_timesteps: 1000000.0
  batch_size: 64
  n_steps: 512
  gamma: 0.98
  learning_rate: 2.0633e-05
  ent_coef: 0.000401762
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.92
  max_grad_norm: 0.8
  vf_coef: 0.58096
  policy_kwargs: dict( log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]) )
  n_folds: 2
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
