# PPG with its constructor defaults: exactly PPG("MlpPolicy", "LunarLander-v3") (one environment),
# to check that the defaults land LunarLander within 1M steps.
LunarLander-v3:
  n_envs: 1
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
