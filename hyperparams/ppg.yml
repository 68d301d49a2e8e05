# rl-zoo3-format hyperparameters for sb3_pgx.PPG (key: ppg).
# Rollout settings follow rl-zoo3's tuned PPO entries for the same task (so PPG and PPO see the same data);
# the PPG-specific knobs (N_pi, E_pi, E_V, E_aux, beta_clone) were chosen by short runs, see benchmarks/results/.

# CartPole-v1: the best trial of a 30-trial, 2-worker Optuna study (benchmarks/results/archive/tuning_ppg_cartpole.md);
# over 3 seeds at 100k steps it ends at 500.0 +/- 0 and reaches 475 at 13.3k steps, against 495.7 +/- 6.1 and 15k for
# the previous entry (rl-zoo3's PPO rollouts), at 0.65x the steps/s (256-256 networks).
CartPole-v1:
  n_envs: 8
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 64
  batch_size: 32
  gamma: 0.9962759912113014
  gae_lambda: 0.9968063401030026
  learning_rate: !!float 9.408182575240894e-05
  ent_coef: 0.028057703022132556
  clip_range: 0.1
  n_epochs: 4
  max_grad_norm: 0.9939649826989416
  n_value_epochs: 2
  n_policy_iterations: 4
  n_aux_epochs: 6
  beta_clone: 1.2447960929595743
  aux_batch_size: 128
  policy_kwargs: "dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.Tanh)"

# LunarLander-v3: rl-zoo3's PPO rollout. Re-checked with per-network gradient clipping (3 seeds, 1M steps:
# 264.5 +/- 9.4 vs PPO's 253.5 +/- 4.5, benchmarks/results/ppg_lunarlander.md); larger policy-phase minibatches
# (512, 2048: 8 per epoch as the reference code) ended lower on seed 0 (247.6, 194.1 vs 251.2).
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
PathFollowing-v0: &path_following_ppg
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

# the MuJoCo robot (PathFollowingMujoco-v0): the kinematic robot's entry
PathFollowingMujoco-v0: *path_following_ppg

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

# MuJoCo: rl-zoo3's tuned PPO entries for the -v4 tasks (its hyperparams/ppo.yml; the zoo has none for -v5) for
# the rollouts, the optimiser and the network, so that PPG and PPO see the same data; separate policy and value
# networks (arch dual) trained for PPO's epochs each, and the PPG paper's auxiliary phase (every 32 policy
# iterations, 6 epochs, beta_clone 1). The tuning ppg_hopper (20 trials of 300k steps over rl-zoo3's whole PPO space
# plus PPG's keys) is not used: no trial learned to hop within 300k steps (best 1203, about what standing upright
# earns), which PPO with these settings did in 2 of its 3 runs of the study kl_penalty.
Hopper-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  batch_size: 32
  n_steps: 512
  gamma: 0.999
  learning_rate: !!float 9.80828e-05
  ent_coef: 0.00229519
  clip_range: 0.2
  n_epochs: 5
  n_value_epochs: 5
  gae_lambda: 0.99
  max_grad_norm: 0.7
  n_policy_iterations: 32
  n_aux_epochs: 6
  beta_clone: 1.0
  aux_batch_size: 512
  arch: 'dual'
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"

Walker2d-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  batch_size: 32
  n_steps: 512
  gamma: 0.99
  learning_rate: !!float 5.05041e-05
  ent_coef: 0.000585045
  clip_range: 0.1
  n_epochs: 20
  n_value_epochs: 20
  gae_lambda: 0.95
  max_grad_norm: 1.0
  n_policy_iterations: 32
  n_aux_epochs: 6
  beta_clone: 1.0
  aux_batch_size: 512
  arch: 'dual'

HalfCheetah-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  batch_size: 64
  n_steps: 512
  gamma: 0.98
  learning_rate: !!float 2.0633e-05
  ent_coef: 0.000401762
  clip_range: 0.1
  n_epochs: 20
  n_value_epochs: 20
  gae_lambda: 0.92
  max_grad_norm: 0.8
  n_policy_iterations: 32
  n_aux_epochs: 6
  beta_clone: 1.0
  aux_batch_size: 512
  arch: 'dual'
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"

# MinAtar (the `minatar` extra; Young and Tian 2019): MinAtar's own baseline network
# (sb3_pgx.common.torch_layers.MinAtarCNN) under the sampled heads, 8 envs, 5M steps. The other keys are the best of
# 20 trials of 500k steps on Breakout-v1 with PPG's cost per step bounded (the tuning `minatar`, variant ppg_capped,
# benchmarks/results/tuning_minatar.md; at most 5 policy, 4 value and 6 auxiliary epochs, minibatches of at least 128),
# used for every game: one network with the value head on detached features (arch detach), an auxiliary phase every
# 2 rollouts of 8 x 2048 steps. Its trial took 286 s against 145 s for PPO's best. The best trial of the unbounded
# space (20 policy epochs, minibatches of 256) reached a similar value at 14 times PPO's cost.
MinAtar/Breakout-v1: &minatar
  n_envs: 8
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  n_steps: 2048
  batch_size: 512
  n_epochs: 5
  n_value_epochs: 2
  learning_rate: 0.00089665191
  clip_range: 0.2
  gamma: 0.9926205808
  gae_lambda: 0.954276575
  ent_coef: 6.952245e-06
  max_grad_norm: 1.2513088
  n_policy_iterations: 2
  n_aux_epochs: 4
  beta_clone: 3.360918
  aux_batch_size: 256
  arch: 'detach'
  policy_kwargs: "dict(features_extractor_class=MinAtarCNN, net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.Tanh)"

MinAtar/SpaceInvaders-v1:
  <<: *minatar

MinAtar/Asterix-v1:
  <<: *minatar

MinAtar/Seaquest-v1:
  <<: *minatar

MinAtar/Freeway-v1:
  <<: *minatar
