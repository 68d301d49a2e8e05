# rl-zoo3-format hyperparameters for SB3's DDPG on the path-following environments of sb3_pgx.envs.
# Used by `python -m sb3_pgx train --algo ddpg` only for the envs listed here (the zoo's own ddpg.yml otherwise).
# Exploration is Ornstein-Uhlenbeck noise on the actions, as in the path-following talk (Micko, Lee, Suen, "Reinforcement Learning: Mobile Robot Systems").

PathFollowing-v0: &path_following_ddpg
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 1e-3
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  noise_type: 'ornstein-uhlenbeck'
  noise_std: 0.15
  policy_kwargs: "dict(net_arch=[256, 256])"

# the MuJoCo robot (PathFollowingMujoco-v0): the kinematic robot's entry
PathFollowingMujoco-v0: *path_following_ddpg

PathFollowingPID-v0:
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  env_kwargs:
    observation: 'rich'
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 1e-3
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  noise_type: 'ornstein-uhlenbeck'
  noise_std: 0.15
  policy_kwargs: "dict(net_arch=[256, 256])"
