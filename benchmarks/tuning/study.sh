#!/bin/bash
# N rl-zoo3 workers (default 2) filling one Optuna study for one algorithm and env, through our command line.
#
#   benchmarks/tuning/study.sh STORAGE STUDY_NAME TOTAL_TRIALS [extra zoo train flags...]
#   e.g. benchmarks/tuning/study.sh benchmarks/logs/tuning/ppg.log ppg-cartpole 30 --algo ppg --env CartPole-v1 -n 40000
#
# STORAGE is a journal file (*.log), sqlite:///file.db or postgresql://... ; the workers stop when the study holds
# TOTAL_TRIALS trials (rl-zoo3's --max-total-trials). Each worker logs to <logs>/tuning/<study>_worker<i>.log.
set -euo pipefail
cd "$(dirname "$0")/../.."
STORAGE=$1; STUDY=$2; TOTAL=$3; shift 3
WORKERS=${WORKERS:-2}
LOGS=${LOGS:-benchmarks/logs/tuning}
mkdir -p "$LOGS"
pids=()
for i in $(seq 1 "$WORKERS"); do
  python -m sb3_pgx train "$@" -optimize --storage "$STORAGE" --study-name "$STUDY" \
    --n-trials "$TOTAL" --max-total-trials "$TOTAL" --n-jobs 1 --seed "$i" --num-threads 1 \
    --no-optim-plots -f "$LOGS/${STUDY}_worker$i" > "$LOGS/${STUDY}_worker$i.log" 2>&1 &
  pids+=($!)
done
status=0
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
