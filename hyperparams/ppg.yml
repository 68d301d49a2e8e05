# rl-zoo3-format hyperparameters for sb3_pgx.PPG (key: ppg).
# Rollout settings follow rl-zoo3's tuned PPO entries for the same task (so PPG and PPO see the same data);
# the PPG-specific knobs (N_pi, E_pi, E_V, E_aux, beta_clone) were chosen by short runs, see benchmarks/results/.

CartPole-v1:
  n_envs: 8
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 32
  batch_size: 256
  gae_lambda: 0.8
  gamma: 0.98
  n_epochs: 20
  n_value_epochs: 20
  n_policy_iterations: 4
  n_aux_epochs: 6
  aux_batch_size: 256
  ent_coef: 0.0
  learning_rate: lin_0.001
  clip_range: lin_0.2

LunarLander-v3:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  n_value_epochs: 4
  n_policy_iterations: 4
  n_aux_epochs: 6
  aux_batch_size: 512
  beta_clone: 1.0
  ent_coef: 0.01

LunarLanderContinuous-v3:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  n_value_epochs: 4
  n_policy_iterations: 4
  n_aux_epochs: 6
  aux_batch_size: 512
  beta_clone: 1.0
  ent_coef: 0.01

Acrobot-v1:
  normalize: true
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 256
  gae_lambda: 0.94
  gamma: 0.99
  n_epochs: 4
  n_value_epochs: 4
  n_policy_iterations: 4
  n_aux_epochs: 6
  aux_batch_size: 512
  ent_coef: 0.0

Pendulum-v1:
  n_envs: 4
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  n_value_epochs: 10
  n_policy_iterations: 2
  n_aux_epochs: 6
  aux_batch_size: 256
  ent_coef: 0.0
  learning_rate: !!float 1e-3
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4

# Path following (sb3_pgx.envs): rollout settings as in our ppo.yml entries for the same envs.
PathFollowing-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 64
  gamma: 0.98
  gae_lambda: 0.95
  n_epochs: 10
  n_value_epochs: 10
  n_policy_iterations: 4
  n_aux_epochs: 6
  aux_batch_size: 256
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(log_std_init=-1.0)"

PathFollowingPID-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  env_kwargs:
    observation: 'rich'
  n_steps: 512
  batch_size: 64
  gamma: 0.98
  gae_lambda: 0.95
  n_epochs: 10
  n_value_epochs: 10
  n_policy_iterations: 4
  n_aux_epochs: 6
  aux_batch_size: 256
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(log_std_init=-1.0)"
