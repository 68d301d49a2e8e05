#!/bin/bash
# Do the bundled K-fold entries (hyperparams/{ppo,trpo,npg}_kfold.yml) learn as well with K > 1 (Method 2)
# as the same entry with K = 1 (the base algorithm)? Each entry at its own budget (or BUDGET steps), 2 seeds.
#   ALGOS (default "ppo trpo npg"), ENVS (default "CartPole-v1 Pendulum-v1 LunarLander-v3"), KS (default "1 2"),
#   SEEDS (default "0 1"), JOBS (default 1), BUDGET (default: each entry's n_timesteps),
#   VARIANTS (default: k1 and m2_k<K> for each K of KS; m1_k<K> adds Method 1, e.g. VARIANTS="k1 m2_k2 m2_k4 m1_k2")
#   GRID (default kfold_check: the grid name, a folder of benchmarks/logs), EXTRA (zoo overrides for every label,
#   e.g. EXTRA="baseline_net_arch:[64,64]" with GRID=kfold_check_critic)
# e.g. KS="1 2 4" ALGOS="trpo npg" ENVS="Hopper-v5 Walker2d-v5 HalfCheetah-v5" JOBS=2 benchmarks/kfold_check.sh
# Then: python benchmarks/report.py --name kfold_check --threshold CartPole-v1=475 Pendulum-v1=-200 LunarLander-v3=200
#       python benchmarks/kfold_pick.py   (K and method per entry: results/kfold_tuning.md)
set -e
cd "$(dirname "$0")/.."
source benchmarks/kfold_grid.sh
suffixes=()
if [[ -n ${VARIANTS:-} ]]; then
  read -r -a suffixes <<< "$VARIANTS"
else
  for k in ${KS:-1 2}; do
    if [[ $k == 1 ]]; then suffixes+=(k1); else suffixes+=("m2_k$k"); fi
  done
fi
status=0
for algo in ${ALGOS:-ppo trpo npg}; do
  kfold_grid "${GRID:-kfold_check}" "${algo}_kfold" "hyperparams/${algo}_kfold.yml" "$algo" "${suffixes[@]}" -- \
    --envs ${ENVS:-CartPole-v1 Pendulum-v1 LunarLander-v3} --seeds ${SEEDS:-0 1} ${BUDGET:+--n-timesteps $BUDGET} \
    --eval-freq 20000 --eval-episodes 5 --jobs ${JOBS:-1} --threads 1 --status-every 900
done
exit $status
