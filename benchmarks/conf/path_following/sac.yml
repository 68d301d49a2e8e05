# SAC (Haarnoja et al., "Soft Actor-Critic Algorithms and Applications", 2018) on the path-following envs: the
# path-following DDPG entry's settings (hyperparams/ddpg.yml) with SAC's own exploration (automatic entropy tuning).
# The study sets the env keywords (action mode, observation, reward, disturbances) per variant.
PathFollowingPID-v0: &path_following
  n_timesteps: !!float 3e4
  policy: 'MlpPolicy'
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  learning_rate: !!float 1e-3
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[256, 256])"

# (u, omega) residuals over a controller (the study sets action_mode and base_controller), on either robot
PathFollowing-v0: *path_following
PathFollowingMujoco-v0: *path_following
