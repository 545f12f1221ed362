#!/usr/bin/env bash
# How long a built-in method runs on past its time-out: one pair swept again
# and again with `--pair-timeout` stepped across the method's whole run, and
# for each time-out the seconds its run took before it returned (a returned
# run has joined every parallel task it started, so no thread of it is left
# on a core). Prints one line per time-out and the largest overshoot.
# Usage: scripts/stop-latency.sh DATA METHOD SHAPE CLASS STRENGTH [FROM TO STEP]
#   e.g. scripts/stop-latency.sh ../shared/data/shrec10 fm 2 isometry 1 0.5 6.5 0.5
set -euo pipefail
data=$1 method=$2 shape=$3 class=$4 strength=$5
from=${6:-0.25} to=${7:-3} step=${8:-0.25}
cd "$(dirname "$0")/.."
cargo build --release -q -p runner
runner=$PWD/target/release/runner
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
worst=0
echo "time-out  status   seconds  past"
for t in $(seq "$from" "$step" "$to"); do
  rm -rf "$tmp/out"
  "$runner" --quiet --data "$data" --methods "$method" --shapes "$shape" \
    --classes "$class" --strengths "$strength" --pairs-at-once 1 \
    --pair-timeout "$t" --out "$tmp/out" > /dev/null
  record=$(find "$tmp/out/records/$method" -name '*.json' | head -1)
  line=$(python3 - "$record" "$t" << 'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
t = float(sys.argv[2])
past = max(0.0, r["seconds"] - t) if r["status"] == "timeout" else 0.0
note = "  (given up on: its thread ran on)" if "runs on" in (r.get("message") or "") else ""
print(f"{t:8.2f}  {r['status']:7}  {r['seconds']:7.2f}  {past:4.2f}{note}")
EOF
)
  echo "$line"
  worst=$(python3 -c "print(max($worst, float('${line}'.split()[3])))")
done
echo "largest overshoot past the time-out: $worst s"
