#!/usr/bin/env bash
# Make the Python environment of the external methods in scripts/external:
# a venv under the project's cache with pyfmaps (pyFM) from PyPI. One command,
# safe to run again (an existing venv is updated, not rebuilt).
#
#     scripts/external/setup.sh            # prints the venv's python
#
# The cache is $SHREC10_CACHE, else $XDG_CACHE_HOME/shrec10-rs, else
# ~/.cache/shrec10-rs: the same directory the runner's `{cache}` placeholder
# names in a methods file.
set -euo pipefail
cache="${SHREC10_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/shrec10-rs}"
venv="$cache/venv-pyfm"
python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
    mkdir -p "$cache"
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "pyfmaps==1.3.1"
"$venv/bin/python" -c "import pyFM, numpy, scipy; print('pyFM', pyFM.__version__ if hasattr(pyFM, '__version__') else '?')" >&2
echo "$venv/bin/python"
