# SB3 PPO reference settings for the benchmarks: rl-zoo3 2.9.2's hyperparams/ppo.yml entries, with its -v4
# MuJoCo entries reused unchanged for -v5 (the zoo has none for v5 and would fall back to its defaults).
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
