#!/bin/bash
# Benchmark: AdaptiveKLPPO (pure penalty at three KL targets, and penalty on top of clipping) against
# SB3 PPO with clip 0.2; LunarLander-v3 with rl-zoo3's rollouts, MuJoCo with the PPO paper's settings; 3 seeds x 500k.
# Then: python benchmarks/report.py --name kl_penalty --reference ppo --threshold LunarLander-v3=200 Hopper-v5=1000 ...
#       python benchmarks/kl_trace.py
set -e
cd "$(dirname "$0")/.."
V="ppo=ppo:benchmarks/conf/kl_penalty/ppo.yml kl003=ppo_kl:benchmarks/conf/kl_penalty/kl003.yml kl01=ppo_kl:benchmarks/conf/kl_penalty/kl01.yml kl03=ppo_kl:benchmarks/conf/kl_penalty/kl03.yml kl01_clip=ppo_kl:benchmarks/conf/kl_penalty/kl01_clip.yml"
JOBS=${JOBS:-2}
# One grid over all four tasks (seed-major order), so both job slots stay busy until the very end.
python benchmarks/run.py --name kl_penalty --algos ppo kl003 kl01 kl03 kl01_clip --variant $V \
  --envs LunarLander-v3 Hopper-v5 Walker2d-v5 HalfCheetah-v5 --seeds 0 1 2 --n-timesteps 500000 \
  --eval-freq 20000 --eval-episodes 5 --jobs $JOBS --threads 1 --status-every 600
