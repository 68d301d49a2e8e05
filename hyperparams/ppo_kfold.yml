# rl-zoo3-format hyperparameters for sb3_pgx.KFoldPPO (key: ppo_kfold).
# rl-zoo3's tuned PPO entries (MuJoCo -v5 from -v4 where the zoo has no v5 entry) plus the K-fold keywords.
# Tuning of the K-fold keywords: per task, K = 1 / 2 / 4 with Method 2 (and K = 2 with Method 1 on
# CartPole-v1 and Pendulum-v1), 3 seeds at the entry's budget (the kfold_check study,
# benchmarks/studies/kfold_check.yml), ranked by mean - std of each run's last-3-evaluation mean
# (benchmarks/kfold_pick.py -> benchmarks/results/kfold_tuning.md); the pick is the best K > 1.
#   Tuned: all six (CartPole-v1, Pendulum-v1, LunarLander-v3, Hopper-v5, Walker2d-v5, HalfCheetah-v5).
#   Method 1 runs were rerun after the fix of its optimiser state (each fold now starts from the same Adam state).
# MuJoCo tasks: K = 1 / 2 / 4 with Method 2 from the K-fold benchmark's PPO grid (the kfold_ppo study,
#   benchmarks/studies/kfold_ppo.yml, 1M steps, 3 seeds, 8 envs x 64 steps: the zoo entry's 512 steps per update in 8
#   trajectory pieces; the tuned entries take n_envs 8 and n_steps 64 with it).
# CartPole-v1: with the K-fold paper's 32-32 critic (10 epochs) every K > 1 was below K = 1 (500.0 +- 0.0): K = 2 428.8 +- 52.6,
#   K = 4 302.6 +- 136.3, Method 1 K = 2 385.8 +- 16.3. With the policy's 64-64 value architecture and 20 epochs
#   (grid kfold_check_critic) K = 2 and K = 4 reach 500.0 +- 0.0 like K = 1; K = 2 is the cheaper (CPU time 1.6x K = 1, K = 4 2.7x).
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
  baseline_net_arch: [64, 64]
  n_baseline_epochs: 20
# Pendulum-v1: Method 1 with K = 2 -177.6 +- 10.7 (mean - std -188.4), above K = 1 -184.5 +- 16.3 (-200.8); Method 2
#   K = 2 -181.1 +- 11.3, K = 4 -200.3 +- 32.2. CPU time 1.1x K = 1's (first Method 1 runs; the reruns shared
#   2 cores with 3 other runs).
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
  fold_aggregation: parameters
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
# LunarLander-v3: fold critics trained like the value head (64-64, 4 epochs, learning rate 3e-4, minibatch 64; grid
#   kfold_check_critic). Every K > 1 was below K = 1 (264.7 +- 1.2, mean - std 263.5): Method 2 K = 2 215.7 +- 30.0
#   (185.7), K = 4 183.8 +- 3.7 (180.1). CPU time 1.22x / 1.53x K = 1's.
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
  baseline_net_arch: [64, 64]
  n_baseline_epochs: 4
  baseline_learning_rate: 0.0003
  baseline_batch_size: 64
# Hopper-v5: Method 2 with K = 2 905.7 +- 68.6 (mean - std 837.1), above K = 1 902.5 +- 126.2 (776.3); K = 4
#   905.0 +- 73.5 (831.4). CPU time 1.05x K = 1's. Each run's best evaluation was 987-1067 (1,000-step episodes at
#   the healthy reward: standing, not hopping; the zoo's PPO entry does the same, rl-baselines3-zoo#376), so K changed
#   how often a run fell, not how far it hopped.
Hopper-v5:
  normalize: true
  n_envs: 8
  policy: MlpPolicy
  n_timesteps: 1000000.0
  batch_size: 32
  n_steps: 64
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
# Walker2d-v5: every K > 1 was below K = 1 (last-3-evaluation mean 3942.2 +- 129.0, mean - std 3813.2): Method 2
#   K = 4 3248.5 +- 412.4 (2836.1), K = 2 2382.3 +- 608.3 (1774.0); CPU time 1.16x / 1.04x K = 1's. The fold critics
#   are the K-fold paper's 32-32 (10 epochs) while K = 1 uses the policy's 64-64 value head (20 epochs); on CartPole-v1 K > 1
#   fell behind with that critic and matched K = 1 with the value head's size and epochs (above). Here, fold critics
#   trained like the value head (grid kfold_ppo_critic, 3 of 6 runs so far) ended lower still: K = 2 2415.4 / 1858.0
#   (seeds 0 / 1), K = 4 623.8 (seed 0), against K = 1's 4193-4435 (final evaluations).
Walker2d-v5:
  normalize: true
  n_envs: 8
  policy: MlpPolicy
  n_timesteps: 1000000.0
  batch_size: 32
  n_steps: 64
  gamma: 0.99
  learning_rate: 5.05041e-05
  ent_coef: 0.000585045
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.95
  max_grad_norm: 1
  vf_coef: 0.871923
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
# HalfCheetah-v5: every K > 1 was below K = 1 (6111.5 +- 883.2, mean - std 5228.3): Method 2 K = 4 5319.7 +- 374.7
#   (4945.0), K = 2 5172.0 +- 886.7 (4285.2); CPU time 1.25x / 1.07x K = 1's. On the final evaluation alone K = 4's
#   mean - std (5250) equals K = 1's (5245). Fold critics as on Walker2d (the K-fold paper's 32-32, 10 epochs).
HalfCheetah-v5:
  normalize: true
  n_envs: 8
  policy: MlpPolicy
  n_timesteps: 1000000.0
  batch_size: 64
  n_steps: 64
  gamma: 0.98
  learning_rate: 2.0633e-05
  ent_coef: 0.000401762
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.92
  max_grad_norm: 0.8
  vf_coef: 0.58096
  policy_kwargs: dict( log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]) )
  n_folds: 4
  fold_aggregation: gradient
  baseline_net_arch: [32, 32]
  n_baseline_epochs: 10
