#!/bin/bash
source /work/venv/bin/activate
cd /work/main
V="ppo=ppo:benchmarks/conf/kl_penalty/ppo.yml kl003=ppo_kl:benchmarks/conf/kl_penalty/kl003.yml kl01=ppo_kl:benchmarks/conf/kl_penalty/kl01.yml kl03=ppo_kl:benchmarks/conf/kl_penalty/kl03.yml kl01_clip=ppo_kl:benchmarks/conf/kl_penalty/kl01_clip.yml"
JOBS=${JOBS:-1}
# One grid over all four tasks (seed-major order), so both job slots stay busy until the very end.
python benchmarks/run.py --name kl_penalty --algos ppo kl003 kl01 kl03 kl01_clip --variant $V \
  --envs LunarLander-v3 Hopper-v5 Walker2d-v5 HalfCheetah-v5 --seeds 0 1 2 --n-timesteps 500000 \
  --eval-freq 20000 --eval-episodes 5 --jobs $JOBS --threads 1 --status-every 600
