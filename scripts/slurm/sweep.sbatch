#!/usr/bin/env bash
# One shard of a sweep per task of a Slurm job array: task I of N runs
# `runner --shard I/N` into OUT/shards/I. Submit with scripts/slurm/submit.sh
# (the array, then the merge once every task has succeeded), or by hand:
#   sbatch --array=1-N --export=ALL,OUT=DIR,SWEEP_ARGS="--all-methods" scripts/slurm/sweep.sbatch
# Environment: RUNNER (default target/release/runner), OUT (default
# results-slurm), SWEEP_ARGS (default --all-methods; e.g. "--methods sm1,sm2
# --data DIR --classes isometry").
#SBATCH --job-name=shrec10-shard
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-N}"
runner=${RUNNER:-target/release/runner}
out=${OUT:-results-slurm}
count=${SLURM_ARRAY_TASK_COUNT:-${SLURM_ARRAY_TASK_MAX:?}}
mkdir -p "$out/shards"
# shellcheck disable=SC2086 # SWEEP_ARGS is a list of options
exec "$runner" ${SWEEP_ARGS:---all-methods} --quiet --jobs "${SLURM_CPUS_PER_TASK:-2}" \
  --shard "$SLURM_ARRAY_TASK_ID/$count" --out "$out/shards/$SLURM_ARRAY_TASK_ID"
