#!/usr/bin/env bash
# The merge of a sharded sweep (scripts/slurm/sweep.sbatch): every shard's
# records into OUT, Tables 1-6 rebuilt from them, and the report. Submitted
# by scripts/slurm/submit.sh with --dependency=afterok on the array.
# Environment: RUNNER (default target/release/runner), OUT (default results-slurm).
#SBATCH --job-name=shrec10-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%j.out
set -euo pipefail
runner=${RUNNER:-target/release/runner}
out=${OUT:-results-slurm}
shopt -s nullglob
shards=("$out"/shards/*/)
[ ${#shards[@]} -gt 0 ] || { echo "$out/shards: no shard directory" >&2; exit 1; }
"$runner" tables --results "${shards[@]}" --out "$out"
"$runner" report --results "$out" --out "$out/report.html"
