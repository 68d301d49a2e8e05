# rl-zoo3-format hyperparameters for SB3's PPO on the path-following environments of sb3_pgx.envs ONLY.
# `python -m sb3_pgx train --algo ppo` uses this file only for the envs listed here and rl-zoo3's own ppo.yml for
# every other env, so do not add entries for the zoo's envs here.

PathFollowing-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 64
  gamma: 0.98
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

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
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
