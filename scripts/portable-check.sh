#!/usr/bin/env bash
# Whether the tables depend on the CPU's instruction set: the same sweep by
# the native build (AVX-512 where the CPU has it) and by the portable build
# of scripts/build-portable.sh (x86-64-v3 kernels at most), every record's D
# and every cell of tables.md compared at the tables' two decimals.
# Usage: scripts/portable-check.sh OUT [SWEEP OPTIONS...]
#   e.g. scripts/portable-check.sh /tmp/portable --all-methods
#        scripts/portable-check.sh /tmp/portable --data ../shared/data/shrec10 --classes isometry --all-methods
# Exit status 1 when a cell or a record differs at two decimals. A finished
# sweep is resumed, not run again; NATIVE and PORTABLE name programs to use
# instead of building them.
set -euo pipefail
[ $# -ge 1 ] || { sed -n 2,11p "$0"; exit 2; }
out=$1
shift
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
if [ ! -x "$out/native-runner" ]; then
  if [ -z "${NATIVE:-}" ]; then
    cargo build --release -q -p runner --manifest-path "$root/Cargo.toml"
    NATIVE=$root/target/release/runner
  fi
  cp "$NATIVE" "$out/native-runner"
fi
if [ ! -x "$out/portable-runner" ]; then
  [ -n "${PORTABLE:-}" ] || PORTABLE=$("$root/scripts/build-portable.sh")
  cp "$PORTABLE" "$out/portable-runner"
fi
for build in native portable; do
  resume=()
  [ -f "$out/$build/sweep.json" ] && resume=(--resume)
  "$out/$build-runner" --quiet "$@" --out "$out/$build" "${resume[@]}"
done
python3 - "$out/native" "$out/portable" << 'EOF'
import json, pathlib, sys

native, portable = map(pathlib.Path, sys.argv[1:3])

def records(root):
    found = {}
    for f in sorted((root / "records").glob("*/*.json")):
        r = json.loads(f.read_text())
        found[(f.parent.name, f.stem)] = (r.get("status"), r.get("score", {}).get("d"),
                                         r.get("provenance", {}).get("program"))
    return found

def cells(root):
    """tables.md's table rows, without the footer that names the program."""
    return [line for line in (root / "tables.md").read_text().splitlines()
            if line.startswith("|")]

a, b = records(native), records(portable)
programs = sorted({r[2] for r in a.values()} | {r[2] for r in b.values()})
print("programs:", "; ".join(str(p) for p in programs))
differ = []
for key in sorted(set(a) | set(b)):
    ra, rb = a.get(key), b.get(key)
    if ra is None or rb is None or ra[0] != rb[0]:
        differ.append((key, ra and ra[:2], rb and rb[:2]))
    elif ra[1] is not None and f"{ra[1]:.2f}" != f"{rb[1]:.2f}":
        differ.append((key, f"{ra[1]:.4f}", f"{rb[1]:.4f}"))
ca, cb = cells(native), cells(portable)
rows = sum(x != y for x, y in zip(ca, cb)) + abs(len(ca) - len(cb))
print(f"{len(a)} records: {len(differ)} differ at two decimals; "
      f"tables.md: {rows} of {max(len(ca), len(cb))} table rows differ")
for key, x, y in differ[:20]:
    print(f"  {key[0]} {key[1]}: native {x}, portable {y}")
if differ or rows:
    sys.exit(1)
EOF
