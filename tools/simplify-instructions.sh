#!/usr/bin/env bash
# Instructions executed by meshwalk's simplifier and by meshoptimizer's on the benchmark
# models, counted by valgrind's callgrind in the same process (the trace example runs
# both): unlike wall-clock times on a shared machine, the counts repeat exactly, so small
# engine changes can be measured. Needs valgrind (apt-get install valgrind).
#
#   tools/simplify-instructions.sh [MODEL...]
#   tools/simplify-instructions.sh --parts MODEL RATIO
#
# --parts breaks one run down: each simplifier's count and the parts it spends them on
# (inclusive counts of the functions that do each part, so the parts of one side add
# up to its total only roughly: inlined code counts where it was inlined).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 1; }
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(stanford-bunny fandisk rocker-arm spot beetle)
cargo build --release --locked -p meshwalk-simplify --example trace >&2
out=$(mktemp)
listing=$(mktemp)
trap 'rm -f "$out" "$listing"' EXIT
# Run from / : in the source tree callgrind_annotate shortens the paths and lists a
# function's lines from its own file apart from those inlined from others.
annotate() { (cd / && callgrind_annotate --inclusive=yes "$@" "$out" 2>/dev/null); }
# Profiles one run of trace on model $1 at ratio $2, and lists its inclusive counts once
# for every `count` that follows.
profile() {
  RUNS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
    ./target/release/examples/trace "$1" "$2" >/dev/null 2>&1
  annotate >"$listing"
}
# Inclusive instruction count of the first function whose line in the listing holds the
# text $1.
count() {
  awk -v text="$1" '!found && index($0, text) { gsub(",", "", $1); print $1; found = 1 }' "$listing"
}
# Prints a table row: a part's name and its count in millions.
row() { awk -v n="$1" -v c="${2:-0}" 'BEGIN { printf "| %s | %.1fM |\n", n, c / 1e6 }'; }
if [ "${models[0]:-}" = --parts ]; then
  [ ${#models[@]} -eq 3 ] || { echo "usage: $0 --parts MODEL RATIO" >&2; exit 2; }
  profile "${models[1]}" "${models[2]}"
  run=$(count "collapse::Engine>::run [")
  valid=$(count "collapse::Engine>::valid [")
  commit=$(count "collapse::Engine::commit [")
  lift=$(count "collapse::Engine>::lift_of [")
  reseat=$(count "reseat::Regions::reseat [")
  new=$(count "collapse::Engine::new [")
  classify=$(count "classify::classify [")
  fans=$(count "weld::Fans::rebuild [")
  # The first pass's fans are built in Engine::new: the rebuilds are the rest.
  first_fans=$(annotate --tree=calling |
    awk '/\* .*collapse::Engine::new \[/ { inside = 1; next } inside && /^$/ { inside = 0 }
         inside && /weld::Fans::rebuild/ { gsub(",", "", $1); print $1 }')
  all=$(count "meshwalk_simplify::simplify ")
  weld=$(count "weld::Topology::new [")
  echo "| meshwalk, ${models[1]} at ${models[2]} | instructions |"
  echo "|---|---:|"
  row "all" "$all"
  row "welding (Topology::new)" "$weld"
  row "quadrics, flags, first fans (Engine::new)" "$new"
  row "… of which classify" "$classify"
  row "… of which the first pass's fans" "$first_fans"
  row "fans rebuilt after each pass and for re-seating (Fans::rebuild)" "$((fans - first_fans))"
  row "proposals' lift (Engine::lift_of)" "$lift"
  row "collapse checks (Engine::valid)" "$valid"
  row "collapses applied (Engine::commit)" "$commit"
  row "re-seating (Regions::reseat)" "$reseat"
  row "proposals, sorting, pass loop (Engine::run's own)" \
    "$(awk -v a="$run" -v b="$valid" -v c="$commit" -v d="$lift" -v e="$reseat" -v f="$fans" \
      -v g="$first_fans" 'BEGIN { print a - b - c - d - e - (f - g) }')"
  row "the rest (checking the input, the output's arrays)" "$((all - weld - new - run))"
  echo
  theirs=$(count "meshopt_simplify ")
  rank=$(count "meshopt::rankEdgeCollapses")
  adjacency=$(count "meshopt::updateEdgeAdjacency")
  kinds=$(count "meshopt::classifyVertices")
  quadrics=$(count "meshopt::quadricFromTriangle")
  sorting=$(count "meshopt::sortEdgeCollapses")
  echo "| meshoptimizer, ${models[1]} at ${models[2]} | instructions |"
  echo "|---|---:|"
  row "all" "$theirs"
  row "edge ranking (rankEdgeCollapses)" "$rank"
  row "adjacency for every pass (updateEdgeAdjacency)" "$adjacency"
  row "classify (classifyVertices)" "$kinds"
  row "quadrics (quadricFromTriangle)" "$quadrics"
  row "sorting (sortEdgeCollapses)" "$sorting"
  row "the rest (welding, collapses checked and applied, remapping)" \
    "$((theirs - rank - adjacency - kinds - quadrics - sorting))"
  exit 0
fi
echo "| model | target | meshwalk instructions | meshopt instructions | ratio |"
echo "|---|---|---:|---:|---:|"
for model in "${models[@]}"; do
  for ratio in 0.25 0.1; do
    profile "$model" "$ratio"
    ours=$(count "meshwalk_simplify::simplify ")
    theirs=$(count "meshopt_simplify ")
    awk -v m="$model" -v r="$ratio" -v o="$ours" -v t="$theirs" \
      'BEGIN { printf "| %s | %d %% | %.1fM | %.1fM | %.2f |\n", m, r * 100, o / 1e6, t / 1e6, o / t }'
  done
done
