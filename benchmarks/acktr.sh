#!/bin/bash
# Benchmark: ACKTR (hyperparams/acktr.yml) against SB3 A2C and PPO with rl-zoo3's settings
# (benchmarks/conf/a2c.yml, benchmarks/conf/ppo.yml), 3 seeds; LunarLander-v3 1M steps, MuJoCo 500k steps.
# MuJoCo first: ACKTR's untried MuJoCo settings show early whether they learn.
# Then: python benchmarks/report.py --name acktr --reference a2c --threshold LunarLander-v3=200 Hopper-v5=1000 HalfCheetah-v5=1500
set -e
cd "$(dirname "$0")/.."
JOBS=${JOBS:-2}
python benchmarks/run.py --name acktr --algos ${ALGOS:-acktr a2c ppo} --conf a2c=benchmarks/conf/a2c.yml ppo=benchmarks/conf/ppo.yml \
  --envs Hopper-v5 HalfCheetah-v5 LunarLander-v3 --seeds 0 1 2 --budget LunarLander-v3=1000000 Hopper-v5=500000 \
  HalfCheetah-v5=500000 --eval-freq 20000 --eval-episodes 5 --jobs "$JOBS" --threads 1 --status-every 600
