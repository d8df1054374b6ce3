#!/usr/bin/env bash
# `make test-cluster`: the package's SLURM path, run for real on a one-node cluster on this machine.
#   1. start the one-node SLURM of experiments/slurm_one_node.sh (installing it if missing);
#   2. a two-job sweep (wheeled and swimmer forward, 2 seeds, 500 iterations) through
#      hydra/launcher=slurm, i.e. hydra-submitit-launcher calling sbatch;
#   3. check that SLURM ran both jobs to completion, that each wrote its seeds' metrics.json, and
#      that `python -m snake_dqn.report sweep` reads the sweep without a failed job;
#   4. stop the daemons step 1 started (on success and on failure).
# Outputs: results/test_cluster/ or $TEST_CLUSTER_OUT (runs/, the sweep report). Needs root.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
OUT=${TEST_CLUSTER_OUT:-results/test_cluster}
start=$(date +%s)

trap 'experiments/slurm_one_node.sh down' EXIT
experiments/slurm_one_node.sh up
eval "$(experiments/slurm_one_node.sh env)"

rm -rf "$OUT/runs"
echo "== a two-job sweep through hydra/launcher=slurm (partition local)"
# submitit asks sacct for job states; a one-node cluster has no accounting database, so it warns
# and reads each job's result file instead: those warnings are left out of the console.
{ "$PY" -m snake_dqn.train -m hydra/launcher=slurm hydra.launcher.partition=local \
    hydra.launcher.timeout_min=10 hydra.sweep.dir="$OUT/runs" \
    'hydra.sweep.subdir=${robot.name}-${task.name}' \
    robot=wheeled,swimmer task=forward n_seeds=2 agent.episodes=1 \
    progress=false write_gait_figure=false checkpoint_every=0 2>&1; } \
    | { grep -v -e "Bypassing sacct error" -e "accounting storage is disabled" || true; }

echo "== checks"
fail() { echo "test-cluster: FAILED: $*" >&2; exit 1; }
for job in wheeled-forward swimmer-forward; do
    for seed in 0 1; do
        [ -s "$OUT/runs/$job/seed_$seed/metrics.json" ] || fail "$job seed $seed wrote no metrics.json"
    done
done
ids=$(ls "$OUT/runs/.submitit" | grep -E '^[0-9]+_[0-9]+$' || true)
[ "$(echo "$ids" | wc -w)" = 2 ] || fail "expected 2 SLURM array tasks in $OUT/runs/.submitit, found: $ids"
for id in $ids; do
    experiments/slurm_wait_job.sh "$id" || fail "SLURM job $id did not complete"
done
"$PY" -m snake_dqn.report sweep --runs "$OUT/runs" --out "$OUT" --title "test-cluster: two jobs through SLURM" \
    || fail "the sweep report found a failed job"
echo "test-cluster passed in $(( $(date +%s) - start )) s: $OUT/sweep.md"
