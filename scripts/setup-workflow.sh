#!/usr/bin/env bash
# A Python venv with Snakemake and its Slurm executor plugin, from PyPI, for
# workflow/Snakefile. Prints the venv's bin directory (put it on PATH).
# Usage: scripts/setup-workflow.sh [VENV]   (default: the cache's venv-workflow)
set -euo pipefail
cache=${SHREC10_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/shrec10-rs}
venv=${1:-$cache/venv-workflow}
if [ ! -x "$venv/bin/snakemake" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check \
    'snakemake>=8,<10' 'snakemake-executor-plugin-slurm>=1,<2'
fi
"$venv/bin/snakemake" --version >&2
echo "$venv/bin"
