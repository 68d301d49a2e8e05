# AdaptiveKLPPO (bundled entries, penalty with and without clipping, two other KL targets) against SB3's PPO with
# rl-zoo3's settings; one seed.
title: AdaptiveKLPPO against PPO, one seed
variants:
  ppo: {algo: ppo, hyperparams: benchmarks/conf/ppo.yml}
  ppo_kl: {algo: ppo_kl}
  ppo_kl_clip: {algo: ppo_kl, hyperparams: benchmarks/conf/ppo_kl_clip.yml}
  kl003: {algo: ppo_kl, hyperparams: benchmarks/conf/ppo_kl_003.yml}
  kl03: {algo: ppo_kl, hyperparams: benchmarks/conf/ppo_kl_03.yml}
envs: [Hopper-v5, LunarLander-v3]
seeds: [0]
budget: 500000
evaluation: {freq: 20000, episodes: 5}
reference: ppo
thresholds: {Hopper-v5: 1000, LunarLander-v3: 200}
random_scores: {Hopper-v5: 17.0, LunarLander-v3: -191.0}  # benchmarks/random_scores.py, 100 episodes
