#!/usr/bin/env bash
# Long fuzzing runs of the readers with AFL++ through cargo-afl (stable
# toolchain). Installs cargo-afl from crates.io if needed, builds AFL++ and
# the instrumented targets (scripts/fuzz/targets), writes their seeds, runs
# each target for SECONDS and prints executions, paths, crashes and hangs.
#
#   scripts/fuzz/afl.sh [SECONDS] [TARGET...]     # default 300 s; mesh labels map record
#
# Findings stay in scripts/fuzz/targets/out/TARGET/default/{crashes,hangs};
# the figures of the last long run are in docs/reliability.md.
set -euo pipefail
cd "$(dirname "$0")/targets"
seconds="${1:-300}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(mesh labels map record)

command -v cargo-afl > /dev/null || cargo install cargo-afl --locked --version 0.18.2
# AFL++ itself, once per toolchain (an existing build is kept).
if ! built="$(cargo afl config --build 2>&1)" && ! grep -q "already built" <<< "$built"; then
    echo "$built" >&2
    exit 1
fi
cargo afl build --release --quiet
rm -rf seeds
target/release/seeds seeds

export AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1
printf '%-8s %10s %12s %8s %8s %8s\n' target seconds executions paths crashes hangs
for t in "${targets[@]}"; do
    rm -rf "out/$t"
    mkdir -p out
    cargo afl fuzz -V "$seconds" -i "seeds/$t" -o "out/$t" "target/release/$t" > "out-$t.log" 2>&1 || {
        echo "$t: afl-fuzz failed, see scripts/fuzz/targets/out-$t.log" >&2
        exit 1
    }
    stats="out/$t/default/fuzzer_stats"
    value() { awk -F' *: *' -v k="$1" '$1 == k { print $2 }' "$stats"; }
    printf '%-8s %10s %12s %8s %8s %8s\n' "$t" "$(value run_time)" "$(value execs_done)" \
        "$(value corpus_count)" "$(value saved_crashes)" "$(value saved_hangs)"
done
