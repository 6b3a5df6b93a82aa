#!/usr/bin/env bash
# A short run of every fuzz target (CI): cargo-fuzz installed if missing,
# seed corpora from the repository, SECONDS_EACH (default 25) seconds per
# target, one after another. Stable Rust without a sanitizer (`-s none`):
# CI has only the stable toolchain. A crash fails the run and leaves its
# input in fuzz/artifacts/<target>/.
#
#     fuzz/run-smoke.sh            # every target, 25 s each
#     SECONDS_EACH=5 fuzz/run-smoke.sh framer
set -euo pipefail
cd "$(dirname "$0")"
seconds="${SECONDS_EACH:-25}"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(framer sentences ais config scenario)

if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --version 0.13.2 --locked
fi
./seed-corpus.sh
for t in "${targets[@]}"; do
    mkdir -p "runs/$t"
    cargo fuzz run -s none "$t" "runs/$t" "corpus/$t" -- \
        -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 2>&1 | tail -n 12
done
