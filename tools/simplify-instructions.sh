#!/usr/bin/env bash
# Instructions executed by meshwalk's simplifier and by meshoptimizer's on the benchmark
# models, counted by valgrind's callgrind in the same process (the trace example runs
# both): unlike wall-clock times on a shared machine, the counts repeat exactly, so small
# engine changes can be measured. Needs valgrind (apt-get install valgrind).
#
#   tools/simplify-instructions.sh [MODEL...]
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 1; }
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(stanford-bunny fandisk rocker-arm spot beetle)
cargo build --release --locked -p meshwalk-simplify --example trace >&2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# Inclusive instruction count of the first function matching $1 in the profile.
# (awk reads to the end: an early exit would fail the pipeline under pipefail.)
count() {
  callgrind_annotate --inclusive=yes "$out" 2>/dev/null |
    awk -v pattern="$1" '!found && $0 ~ pattern { gsub(",", "", $1); print $1; found = 1 }'
}
echo "| model | target | meshwalk instructions | meshopt instructions | ratio |"
echo "|---|---|---:|---:|---:|"
for model in "${models[@]}"; do
  for ratio in 0.25 0.1; do
    RUNS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
      ./target/release/examples/trace "$model" "$ratio" >/dev/null 2>&1
    ours=$(count "meshwalk_simplify::simplify ")
    theirs=$(count "meshopt_simplify ")
    awk -v m="$model" -v r="$ratio" -v o="$ours" -v t="$theirs" \
      'BEGIN { printf "| %s | %d %% | %.1fM | %.1fM | %.2f |\n", m, r * 100, o / 1e6, t / 1e6, o / t }'
  done
done
