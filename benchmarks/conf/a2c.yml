# SB3 A2C reference settings for the ACKTR benchmark: rl-zoo3 2.9.2's hyperparams/a2c.yml entries, with
# its -v4 MuJoCo entries (normalize: true on A2C's defaults: 1 env, n_steps 5, RMSprop 7e-4) reused for -v5.
LunarLander-v3:
  n_envs: 8
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  gamma: 0.995
  n_steps: 5
  learning_rate: lin_0.00083
  ent_coef: 0.00001
Hopper-v5:
  normalize: true
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
HalfCheetah-v5:
  normalize: true
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
