# rl-zoo3-format hyperparameters for SB3's PPO on the path-following environments of sb3_pgx.envs ONLY.
# `python -m sb3_pgx train --algo ppo` uses this file only for the envs listed here and rl-zoo3's own ppo.yml for
# every other env, so do not add entries for the zoo's envs here.

PathFollowing-v0: &path_following_ppo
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

# the MuJoCo robot (PathFollowingMujoco-v0): the kinematic robot's entry
PathFollowingMujoco-v0: *path_following_ppo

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

# MinAtar (the `minatar` extra; Young and Tian 2019): MinAtar's own baseline network
# (sb3_pgx.common.torch_layers.MinAtarCNN: one 3x3 convolution of 16 channels and 128 units) under the heads that
# rl-zoo3's PPO sampler chose, 8 envs, 5M steps. The other keys are the best of 20 trials of 500k steps on
# Breakout-v1 (the tuning `minatar`, benchmarks/results/tuning_minatar.md; rl-zoo3's PPO search space with minibatches
# of 32 to 1024), used for every game. Before tuning the entry was rl-zoo3's Atari PPO settings (8 envs x 128 steps,
# 4 epochs of minibatches of 256, learning rate and clip range decaying linearly from 2.5e-4 and 0.1).
MinAtar/Breakout-v1: &minatar
  n_envs: 8
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 512
  n_epochs: 5
  learning_rate: 0.00090481295
  clip_range: 0.2
  gamma: 0.984878736
  gae_lambda: 0.976724196
  vf_coef: 0.5
  ent_coef: 0.078233764
  max_grad_norm: 1.6977522
  policy_kwargs: "dict(features_extractor_class=MinAtarCNN, net_arch=dict(pi=[64], vf=[64]), activation_fn=nn.Tanh)"

MinAtar/SpaceInvaders-v1:
  <<: *minatar

MinAtar/Asterix-v1:
  <<: *minatar

MinAtar/Seaquest-v1:
  <<: *minatar

MinAtar/Freeway-v1:
  <<: *minatar
