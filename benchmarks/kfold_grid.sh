# Sourced by kfold.sh and kfold_check.sh: one benchmarks/run.py grid of a K-fold algorithm at several K.
#   kfold_grid <grid name> <zoo algo> <hyperparameter file> <label prefix> <label suffix...> -- <run.py arguments...>
# A suffix names K and the method: k1 (n_folds 1: the base algorithm), m2_k<K> (Method 2, gradient averaging) or
# m1_k<K> (Method 1, parameter averaging); the run label is <prefix>_<suffix>. EXTRA="KEY:VALUE ..." adds zoo
# hyperparameter overrides to every label. A failing grid sets status=1 and does not stop the caller.
kfold_grid() {
  local name=$1 algo=$2 conf=$3 prefix=$4 labels=() variants=() params=()
  shift 4
  while [[ $# -gt 0 && $1 != -- ]]; do
    local label="${prefix}_$1" k=${1##*k} method=gradient
    [[ $1 == m1_* ]] && method=parameters
    labels+=("$label")
    variants+=("$label=$algo:$conf")
    params+=("$label=n_folds:$k fold_aggregation:'$method'${EXTRA:+ $EXTRA}")
    shift
  done
  [[ $# -gt 0 ]] && shift  # the --
  python benchmarks/run.py --name "$name" --algos "${labels[@]}" --variant "${variants[@]}" --params "${params[@]}" \
    "$@" || status=1
}
