#!/usr/bin/env bash
# Inspect every real mesh of the reference data and time the k = 100 cotangent
# spectrum of each null shape. Not part of CI: it needs ../shared/data (or the
# directory given as the first argument) and takes about half a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${1:-../shared/data}"
if [ ! -d "$data" ]; then
  echo "no reference data at $data" >&2
  exit 1
fi
cargo build --release -q -p runner
runner=target/release/runner
for f in "$data"/shrec10/*.off "$data"/tosca/*.off; do
  "$runner" mesh-info "$f" | tr -d '\n ' ; echo
done
for f in "$data"/shrec10/0002.null.0.off "$data"/shrec10/0003.null.0.off "$data"/tosca/david0.off; do
  "$runner" spectrum "$f" --k 100 | grep -E '"(file|seconds|max_residual|orthogonality_error)"' | tr -d '\n' ; echo
done
