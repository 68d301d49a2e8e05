# rl-zoo3-format hyperparameters for sb3_pgx.AdaptiveKLPPO (key: ppo_kl). Pure penalty (no clipping), beta_0 = 1.
# Classic control and LunarLander: rl-zoo3's tuned PPO entries for the same task (schedules on clip_range dropped)
# with d_targ = 0.01, the PPO paper's best of 0.003/0.01/0.03.
# MuJoCo: the PPO paper's settings (Schulman et al. 2017, Table 3; SB3's PPO defaults) with the kl_target that did best
# per task in our benchmark (the kl_penalty study, benchmarks/studies/kl_penalty.yml, 3 seeds x 500k steps;
# report benchmarks/results/archive/kl_penalty.md):
# Hopper 0.003, Walker2d 0.03, HalfCheetah 0.03 (behind PPO's clipping on HalfCheetah in that run; its raw logs are
# lost, and a rerun of kl_target 0.01 alone, benchmarks/results/kl_penalty.md, put 0.01 ahead there).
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
  kl_target: 0.01
Acrobot-v1:
  normalize: true
  n_envs: 16
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 256
  gae_lambda: 0.94
  gamma: 0.99
  n_epochs: 4
  ent_coef: 0.0
  kl_target: 0.01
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
  use_sde: true
  sde_sample_freq: 4
  kl_target: 0.01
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
  kl_target: 0.01
LunarLanderContinuous-v3:
  n_envs: 16
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  ent_coef: 0.01
  kl_target: 0.01
Hopper-v5: &mujoco
  normalize: true
  n_envs: 1
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  kl_target: 0.003
Walker2d-v5:
  <<: *mujoco
  kl_target: 0.03
HalfCheetah-v5:
  <<: *mujoco
  kl_target: 0.03
