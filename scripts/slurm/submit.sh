#!/usr/bin/env bash
# Submit a sweep to Slurm as a job array of N shards and a merge job that
# waits for all of them (--dependency=afterok); prints the two job ids.
# Usage: scripts/slurm/submit.sh N OUT [SWEEP OPTIONS...] [-- SBATCH OPTIONS...]
#   scripts/slurm/submit.sh 20 results-slurm --all-methods -- --partition=short
# Run from the repository's root, with the runner built
# (cargo build --release -p runner) on a file system the nodes share.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N OUT [SWEEP OPTIONS...] [-- SBATCH OPTIONS...]" >&2
  exit 2
fi
n=$1 out=$2
shift 2
sweep=() sbatch_opts=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; sbatch_opts=("$@"); break; fi
  sweep+=("$1"); shift
done
[ ${#sweep[@]} -gt 0 ] || sweep=(--all-methods)
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out/logs"
export RUNNER=${RUNNER:-$PWD/target/release/runner} OUT=$out SWEEP_ARGS="${sweep[*]}"
array=$(sbatch --parsable --array="1-$n" --output="$out/logs/shard-%a.out" \
  "${sbatch_opts[@]}" "$here/sweep.sbatch")
merge=$(sbatch --parsable --dependency="afterok:${array%%;*}" --output="$out/logs/merge.out" \
  "${sbatch_opts[@]}" "$here/merge.sbatch")
echo "array ${array%%;*} merge ${merge%%;*}"
