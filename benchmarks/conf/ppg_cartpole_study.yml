# PPG on CartPole-v1 with the best trial (number 14, 500.0 at 40k steps; tied with trials 15, 17, 21, 22, 23) of the
# 30-trial, 2-worker study `ppg-cartpole` (benchmarks/tuning/study.sh, TPE + median pruner, 40k steps per trial),
# as rl-zoo3's --trial-id would rebuild it (sb3_pgx.samplers.convert_ppg). n_envs and n_timesteps as in hyperparams/ppg.yml.
CartPole-v1:
  n_envs: 8
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 64
  batch_size: 32
  gamma: 0.9962759912113014
  gae_lambda: 0.9968063401030026
  learning_rate: 9.408182575240894e-05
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
