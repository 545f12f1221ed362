#!/usr/bin/env bash
# Whether the methods' results turn on the last bit: the dataset copied with
# every vertex moved by a seeded jitter of 1e-9 mean edge lengths (`runner
# jitter`), both copies swept with the same methods, and per method how many
# records moved by more than max(0.05, 2%) of D, the largest move, and the
# Average at <= 5 of both sweeps side by side.
# Usage: scripts/stability.sh OUT [SWEEP OPTIONS...]
#   e.g. scripts/stability.sh /tmp/stability --all-methods
#        scripts/stability.sh /tmp/stability --data ../shared/data/shrec10 --methods fm
# Without --data, the embedded default dataset. SCALE and SEED (environment)
# change the jitter (default 1e-9 and 1); RUNNER names a program to use
# instead of building one. A finished sweep is resumed, not run again.
# With --check, the exit status is 1 when a record moved (or was scored in
# one sweep only): the CI check.
set -euo pipefail
[ $# -ge 1 ] || { sed -n 2,12p "$0"; exit 2; }
out=$(realpath -m "$1")
shift
data=()
args=()
check=0
while [ $# -gt 0 ]; do
  case $1 in
    --check) check=1; shift ;;
    --data) data=(--data "$(realpath "$2")"); shift 2 ;;
    --data=*) data=(--data "$(realpath "${1#--data=}")"); shift ;;
    *) args+=("$1"); shift ;;
  esac
done
cd "$(dirname "$0")/.."
mkdir -p "$out"
# One program for both sweeps, whatever is built meanwhile.
if [ ! -x "$out/runner" ]; then
  if [ -n "${RUNNER:-}" ]; then
    cp "$RUNNER" "$out/runner"
  else
    cargo build --release -q -p runner
    cp target/release/runner "$out/runner"
  fi
fi
runner=$out/runner
if [ ! -f "$out/jittered-data.complete" ]; then
  "$runner" jitter "${data[@]}" --out "$out/jittered-data" \
    --scale "${SCALE:-1e-9}" --seed "${SEED:-1}" > "$out/jitter.json"
  touch "$out/jittered-data.complete"
fi
resume=()
[ -f "$out/base/sweep.json" ] && resume=(--resume)
"$runner" --quiet "${data[@]}" "${args[@]}" --out "$out/base" "${resume[@]}"
resume=()
[ -f "$out/jittered/sweep.json" ] && resume=(--resume)
"$runner" --quiet --data "$out/jittered-data" "${args[@]}" --out "$out/jittered" "${resume[@]}"
python3 - "$out/base" "$out/jittered" "$check" << 'EOF'
import json, pathlib, sys

base, jittered = map(pathlib.Path, sys.argv[1:3])
check = sys.argv[3] == "1"

def scores(root):
    found = {}
    for f in sorted((root / "records").glob("*/*.json")):
        r = json.loads(f.read_text())
        if r.get("status") == "ok":
            found[(f.parent.name, f.stem)] = r["score"]["d"]
    return found

def averages(root):
    """Each method's Average at <= 5 from tables.md ("Table N. METHOD: ...")."""
    found, method = {}, None
    for line in (root / "tables.md").read_text().splitlines():
        if line.startswith("Table ") and ": mean geodesic error D" in line:
            method = line.split(". ", 1)[1].split(":", 1)[0]
        elif line.startswith("| Average") and method:
            found[method] = line.split("|")[-2].strip()
            method = None
    return found

a, b = scores(base), scores(jittered)
avg_a, avg_b = averages(base), averages(jittered)
print(f"{'method':<12} {'records':>7} {'moved':>5}  largest move (pair: D, jittered)"
      f"            Average <=5: base  jittered")
all_moved = 0
for method in sorted({m for m, _ in a}):
    pairs = [p for m, p in a if m == method and (m, p) in b]
    moved, largest = 0, (0.0, None)
    for p in pairs:
        d0, d1 = a[(method, p)], b[(method, p)]
        delta = abs(d1 - d0)
        if delta > max(0.05, 0.02 * d0):
            moved += 1
        if delta > largest[0]:
            largest = (delta, f"{p}: {d0:.2f}, {d1:.2f}")
    all_moved += moved
    where = largest[1] or "-"
    print(f"{method:<12} {len(pairs):>7} {moved:>5}  {largest[0]:6.2f} ({where})"
          f"{'':<{max(0, 34 - len(where))}} {avg_a.get(method, '-'):>6}  {avg_b.get(method, '-'):>8}")
missing = sorted(set(a) ^ set(b))
if missing:
    print(f"{len(missing)} records scored in one sweep only, e.g. {missing[0]}")
if check and (all_moved or missing):
    sys.exit(f"stability: {all_moved} records moved by more than max(0.05, 2%) of D, "
             f"{len(missing)} scored in one sweep only")
EOF
