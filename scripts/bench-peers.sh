#!/usr/bin/env bash
# The two per-shape costs of a sweep as whole processes against their peers,
# alternating in one run on this machine: `runner spectrum MESH --k 100`
# against scipy's eigsh in shift-invert mode, and `runner geodesic` with fast
# marching from 20 sources (reading, setup and writing included) against
# potpourri3d's fast marching. The peers come from PyPI into a venv in the
# cache. Prints each run's wall time and the ratios.
# Usage: scripts/bench-peers.sh [MESH] [ROUNDS]   (default david0, 5 rounds)
set -euo pipefail
mesh=${1:-../shared/data/tosca/david0.off}
rounds=${2:-5}
cd "$(dirname "$0")/.."
cache=${SHREC10_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/shrec10-rs}
venv=$cache/venv-peers
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import potpourri3d, scipy' 2> /dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check potpourri3d scipy numpy
fi
cargo build --release -q -p runner
runner=target/release/runner
n=$("$runner" mesh-info "$mesh" | sed -n 's/.*"vertices": \([0-9]*\).*/\1/p')
sources=$(python3 -c "print(','.join(str(i * $n // 20) for i in range(20)))")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
wall() { /usr/bin/time -f %e -o "$tmp/t" "$@" > "$tmp/out" 2>&1 || { cat "$tmp/out" >&2; exit 1; }; cat "$tmp/t"; }
echo "round  spectrum  eigsh  ratio  |  geodesic  potpourri3d  ratio"
for r in $(seq "$rounds"); do
  a=$(wall "$runner" spectrum "$mesh" --k 100)
  b=$(wall "$venv/bin/python" scripts/peers/eigsh.py "$mesh" 100)
  c=$(wall "$runner" geodesic "$mesh" --source "$sources" --method fmm --out "$tmp/ours.txt")
  d=$(wall "$venv/bin/python" scripts/peers/fmm.py "$mesh" "$sources" "$tmp/theirs.txt")
  python3 -c "print(f'{$r:5d}  {$a:8.2f}  {$b:5.2f}  {$a/$b:5.3f}  |  {$c:8.2f}  {$d:11.2f}  {$c/$d:5.3f}')"
done
# The two fields agree (fast marching on the same mesh; geometry-central's
# scheme differs in details).
python3 - "$tmp/ours.txt" "$tmp/theirs.txt" <<'PY'
import sys
a = [list(map(float, l.split())) for l in open(sys.argv[1])]
b = [list(map(float, l.split())) for l in open(sys.argv[2])]
num = sum(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb))
den = sum(abs(y) for rb in b for y in rb)
print(f"fields: mean relative difference {num / den:.4%} over {len(a)} vertices x {len(a[0])} sources")
PY
