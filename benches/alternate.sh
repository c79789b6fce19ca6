#!/usr/bin/env bash
# Two or more builds of vibrocontact timed on the paper-reference curve in alternation, so that
# a machine whose speed drifts over minutes slows them alike. Not part of CI.
#
#   benches/alternate.sh GRID_MM RUNS BINARY...
#   benches/alternate.sh 2.2 5 ./old/vibrocontact target/release/vibrocontact
#
# Each round runs every binary once (`curve --grid-mm GRID_MM --timing`) and prints its `total`
# (surface, plan and curve); the summary gives each binary's fastest and mean total.
set -euo pipefail

if [ "$#" -lt 3 ]; then
    echo "usage: $0 GRID_MM RUNS BINARY..." >&2
    exit 2
fi
grid_mm=$1
runs=$2
shift 2
for binary in "$@"; do
    if [ ! -x "$binary" ]; then
        echo "$0: $binary is not an executable file" >&2
        exit 2
    fi
done
if ! [[ "$runs" =~ ^[1-9][0-9]*$ ]]; then
    echo "$0: RUNS must be a whole number of at least 1, got '$runs'" >&2
    exit 2
fi

out=$(mktemp --suffix=.csv)
trap 'rm -f "$out"' EXIT
for ((round = 1; round <= runs; round++)); do
    for binary in "$@"; do
        report=$("$binary" curve --grid-mm "$grid_mm" --out "$out" --force --timing 2>&1)
        total=$(sed -n 's/^ *total .* \([0-9.]*\) s *$/\1/p' <<<"$report")
        if [ -z "$total" ]; then
            echo "$0: no total line from $binary:" >&2
            echo "$report" >&2
            exit 1
        fi
        echo "round $round  $binary  $total s"
    done
done | awk '
    { print; t = $4; b = $3; if (!(b in best)) { order[++builds] = b; best[b] = t }
      if (t < best[b]) best[b] = t; sum[b] += t; n[b]++ }
    END { for (k = 1; k <= builds; k++) { b = order[k]
            printf "%s: fastest %.3f s, mean %.3f s over %d runs\n", b, best[b], sum[b] / n[b], n[b] } }'
