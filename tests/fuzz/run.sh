#!/bin/sh
# Fuzz every target for a fixed budget, one after the other, from the repository root:
#   tests/fuzz/run.sh [seconds per target, default 120] [target ...]
# Each target starts from its corpus (tests/fuzz/corpus, not committed) and its seeds
# (tests/fuzz/seeds, the shipped presets for `preset`); an input that takes over 10 s is a
# finding too. Crashes and timeouts land in tests/fuzz/artifacts.
# See docs/robustness.md.
set -u
seconds=${1:-120}
[ $# -gt 0 ] && shift
targets=${*:-preset surface_csv surface_npy record_csv parameter_text}
status=0
for target in $targets; do
    seeds=tests/fuzz/seeds/$target
    [ "$target" = preset ] && seeds=presets
    dict=
    [ -f "tests/fuzz/$target.dict" ] && dict=-dict=tests/fuzz/$target.dict
    mkdir -p "tests/fuzz/corpus/$target"
    RUSTC_BOOTSTRAP=1 cargo fuzz run --fuzz-dir tests/fuzz -O "$target" \
        "tests/fuzz/corpus/$target" "$seeds" -- -max_total_time="$seconds" -timeout=10 $dict
    code=$?
    echo "$target: exit $code"
    [ $code -ne 0 ] && status=$code
done
exit $status
