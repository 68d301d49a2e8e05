# rl-zoo3-format hyperparameters for sb3_pgx.ACKTR (key: acktr).
# Rollouts follow rl-zoo3's A2C entries (MuJoCo -v5 from -v4, n_steps 20 as in the paper); learning rate 0.25,
# kl_clip 0.001 and momentum 0.9 are the paper's (kl_clip 0.003 on CartPole-v1, measured better there). MuJoCo:
# no entropy bonus (with ACKTR's default 0.01 the Hopper-v5 policy's std kept growing); 300k-step probes, seed 0,
# eval return: Hopper-v5 3199, HalfCheetah-v5 1386. Benchmark: benchmarks/results/acktr.md.
# kl_clip bounds the quadratic-model KL of the policy's step under the current K-FAC factors and, MlpPolicy's actor
# and critic sharing no parameters, separately the critic's step (under its unit-variance Gaussian model); vf_coef
# scales only the critic's gradient, not its Fisher. The kl_clip values were tuned with the earlier joint region and
# not re-tuned. With the separate regions (3 seeds): LunarLander-v3 256.8 +/- 10.3 at 1M (joint: 135.7 +/- 92.3),
# HalfCheetah-v5 1177.6 +/- 14.8 at 500k (joint: 1443.7 +/- 91.3); the measured KL per update is a median 36x
# (LunarLander) and 5.8x (HalfCheetah) kl_clip. Benchmark: benchmarks/results/acktr.md.
CartPole-v1:
  n_envs: 8
  n_timesteps: 500000.0
  policy: MlpPolicy
  ent_coef: 0.0
  learning_rate: 0.25
  kl_clip: 0.003
  gae_lambda: 0.95
Acrobot-v1:
  normalize: true
  n_envs: 16
  n_timesteps: 500000.0
  policy: MlpPolicy
  ent_coef: 0.0
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
Pendulum-v1:
  normalize: true
  n_envs: 8
  n_timesteps: 1000000.0
  policy: MlpPolicy
  ent_coef: 0.0
  n_steps: 8
  gamma: 0.9
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
LunarLander-v3:
  n_envs: 8
  n_timesteps: 200000.0
  policy: MlpPolicy
  gamma: 0.995
  n_steps: 5
  ent_coef: 1.0e-05
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
LunarLanderContinuous-v3:
  normalize: true
  n_envs: 4
  n_timesteps: 5000000.0
  policy: MlpPolicy
  ent_coef: 0.0
  n_steps: 8
  gamma: 0.99
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
Hopper-v5:
  normalize: true
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_envs: 8
  ent_coef: 0.0
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
Walker2d-v5:
  normalize: true
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_envs: 8
  ent_coef: 0.0
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
HalfCheetah-v5:
  normalize: true
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_envs: 8
  ent_coef: 0.0
  learning_rate: 0.25
  kl_clip: 0.001
  gae_lambda: 0.95
