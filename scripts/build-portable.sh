#!/usr/bin/env bash
# The runner built to use no AVX-512 (x86-64-v3 kernels at most), whatever
# the CPU offers, so that its records can be compared with a native build's
# on one machine. Prints the program's path.
#
# Usage: scripts/build-portable.sh [DIR]   (default target/portable)
#
# faer chooses AVX-512 for its larger matrix products at run time, with no
# feature to turn that off (docs/notes/2026-12-25-faer-avx512-at-run-time.md).
# So this script copies the workspace and faer's registry sources into DIR,
# replaces faer's three run-time AVX-512 tests by `false`, drops the
# `nightly` and `x86-v4` features (pulp's, gemm's and nano-gemm's AVX-512
# paths), and builds the copy with `SHREC10_PORTABLE` set, which the records'
# provenance then names ("x86-64-v3 kernels, portable build"). Nothing is
# changed in the checkout.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
dir=$(realpath -m "${1:-target/portable}")
mkdir -p "$dir"

# faer's sources, as the lock file pins them.
faer_manifest=$(cargo metadata --format-version 1 --locked 2>/dev/null | python3 -c '
import json, sys
m = json.load(sys.stdin)
print(next(p["manifest_path"] for p in m["packages"] if p["name"] == "faer"))')
faer_src=$(dirname "$faer_manifest")
rm -rf "$dir/faer"
cp -r "$faer_src" "$dir/faer"
python3 - "$dir/faer" << 'EOF'
import pathlib, re, sys
root = pathlib.Path(sys.argv[1])
test = re.compile(r'(?:std::arch::|std::)?is_x86_feature_detected!\(\s*"avx512f"\s*\)')
found = 0
for name in ["src/linalg/matmul/mod.rs", "src/linalg/matmul/triangular.rs",
             "src/linalg/matmul/internal/mod.rs"]:
    f = root / name
    text, n = test.subn("false", f.read_text())
    f.write_text(text)
    found += n
if found != 3:
    sys.exit(f"build-portable: expected 3 AVX-512 tests in faer, found {found}: "
             "faer changed, update this script")
EOF

# The workspace as committed or edited (tracked and new files, not target/).
rm -rf "$dir/ws"
mkdir -p "$dir/ws"
git ls-files -z --cached --others --exclude-standard \
  | (cd "$root" && xargs -0 cp -p --parents -t "$dir/ws" 2> /dev/null || true)
python3 - "$dir/ws/Cargo.toml" << 'EOF'
import pathlib, sys
f = pathlib.Path(sys.argv[1])
text = f.read_text()
for old, new in [
    ('features = ["std", "rayon", "sparse-linalg", "nightly"]',
     'features = ["std", "rayon", "sparse-linalg"]'),
    ('pulp = { version = "0.22", features = ["x86-v4"] }', 'pulp = { version = "0.22" }'),
]:
    if old not in text:
        sys.exit(f"build-portable: {old!r} not in Cargo.toml: update this script")
    text = text.replace(old, new)
text += '\n[patch.crates-io]\nfaer = { path = "../faer" }\n'
f.write_text(text)
EOF
# The copy's lints are the checkout's (checked there); faer as a path
# dependency would print its own.
(cd "$dir/ws" && SHREC10_PORTABLE=1 RUSTFLAGS="--cap-lints allow" \
  cargo build --release -q -p runner --target-dir "$dir/target")
echo "$dir/target/release/runner"
