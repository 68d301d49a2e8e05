#!/bin/bash
# Path-following benchmark, training half: 3 seeds of each learner on the path-following envs with the bundled
# hyperparameters (rl-zoo3 format), via the benchmark harness. Evaluation on the 100 fixed paths:
#   python benchmarks/path_following.py --logs benchmarks/logs/path_following
set -e
cd "$(dirname "$0")/.."
JOBS=${JOBS:-2}
python benchmarks/run.py --name path_following --algos ddpg ppo ppg --envs PathFollowing-v0 PathFollowingPID-v0 \
  --seeds 0 1 2 --eval-freq 10000 --eval-episodes 5 --jobs "$JOBS" --threads 1 --status-every 600
