# AdaptiveKLPPO as a pure penalty at three KL targets, and the penalty on top of clipping, against SB3's PPO with
# clipping 0.2: LunarLander-v3 with rl-zoo3's rollouts, MuJoCo with the PPO paper's settings.
title: PPO's adaptive KL penalty against clipping
variants:
  ppo: {algo: ppo, hyperparams: benchmarks/conf/kl_penalty/ppo.yml}
  kl003: {algo: ppo_kl, hyperparams: benchmarks/conf/kl_penalty/kl003.yml}
  kl01: {algo: ppo_kl, hyperparams: benchmarks/conf/kl_penalty/kl01.yml}
  kl03: {algo: ppo_kl, hyperparams: benchmarks/conf/kl_penalty/kl03.yml}
  kl01_clip: {algo: ppo_kl, hyperparams: benchmarks/conf/kl_penalty/kl01_clip.yml}
envs: [LunarLander-v3, Hopper-v5, Walker2d-v5, HalfCheetah-v5]
seeds: [0, 1, 2]
budget: 500000
evaluation: {freq: 20000, episodes: 5}
reference: ppo
thresholds: {LunarLander-v3: 200, Hopper-v5: 1000, Walker2d-v5: 1000, HalfCheetah-v5: 1500}
random_scores: {LunarLander-v3: -191.0, Hopper-v5: 17.0, Walker2d-v5: 1.9, HalfCheetah-v5: -277.8}  # benchmarks/random_scores.py, 100 episodes
headline: [kl01]
report: [comparison, {script: kl_trace.py, args: [--name, kl_penalty]}]
