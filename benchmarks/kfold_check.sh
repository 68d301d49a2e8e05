#!/bin/bash
# Issue 5: do the bundled K-fold entries (hyperparams/{ppo,trpo,npg}_kfold.yml, K = 2) learn as well as the same entry
# with K = 1 (the base algorithm)? CartPole-v1, Pendulum-v1 and LunarLander-v3 at each entry's own budget, 2 seeds.
# Then: python benchmarks/report.py --name kfold_check --threshold CartPole-v1=475 Pendulum-v1=-200 LunarLander-v3=200
set -e
cd "$(dirname "$0")/.."
variants=() params=() labels=()
for algo in ppo trpo npg; do
  for k in 1 2; do
    labels+=("${algo}_k$k")
    variants+=("${algo}_k$k=${algo}_kfold:hyperparams/${algo}_kfold.yml")
  done
  params+=("${algo}_k1=n_folds:1")
done
python benchmarks/run.py --name kfold_check --algos "${labels[@]}" --envs CartPole-v1 Pendulum-v1 LunarLander-v3 \
  --seeds ${SEEDS:-0 1} --variant "${variants[@]}" --params "${params[@]}" --eval-freq 20000 --eval-episodes 5 \
  --jobs ${JOBS:-1} --threads 1 --status-every 900
