#!/usr/bin/env bash
# Benchmark of the whole analysis (issue 2/6): a generated 1,000-file workspace (≥ 20 MB, Lua
# scripts included), checked by lf-check exactly as `lfc check` does, against `luac5.3 -p` over
# the same Lua written out as .lua files plus a single-threaded LF parse of every file.
# Usage: bash crates/lf-check/benches/check_workspace.sh [WORKDIR]   (needs /usr/bin/time, luac5.3)
set -euo pipefail
cd "$(dirname "$0")/../../.."
work="${1:-${TMPDIR:-/tmp}/lf-check-bench}"
target="${CARGO_TARGET_DIR:-target}"
cargo build --release -q -p lf-gen --bin lf-gen
cargo build --release -q -p lf-check --example bench_tools
gen="$target/release/lf-gen"
tools="$target/release/examples/bench_tools"

rm -rf "$work" && mkdir -p "$work"
"$gen" workspace "$work/ws" 20 50 21000 7
echo "input: $(find "$work/ws" -name '*.lf' | wc -l) files, $(du -sb "$work/ws" | cut -f1) bytes"
"$tools" lua "$work/ws" "$work/lua"

measure() { # label, command…
  local label=$1; shift
  /usr/bin/time -v "$@" 2> "$work/time.txt" | sed "s/^/  /"
  echo "$label: wall $(grep 'Elapsed (wall' "$work/time.txt" | awk '{print $NF}'), peak RSS $(grep 'Maximum resident' "$work/time.txt" | awk '{print $NF}') KiB"
}
measure "lf-check (lfc check)" "$tools" check "$work/ws"
measure "LF parse (1 thread)" "$tools" parse "$work/ws"
measure "luac5.3 -p" sh -c "find '$work/lua' -name '*.lua' -print0 | xargs -0 luac5.3 -p"
