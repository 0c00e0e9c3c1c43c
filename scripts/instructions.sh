#!/usr/bin/env bash
# Instruction counts of the hot paths, exact and repeatable (valgrind callgrind):
# runs a workload with N = 0 and N = 200 repetitions and prints the difference per repetition.
# Usage: scripts/instructions.sh            (needs valgrind; builds the examples in release)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example instructions --quiet
bin=target/release/examples/instructions
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
for what in update predict; do
  base=$(count "$bin" 0 "$what")
  full=$(count "$bin" 200 "$what")
  echo "estimator $what (f64): $(( (full - base) / 200 )) instructions per call"
done
base=$(count "$bin" 0 replay)
full=$(count "$bin" 1 replay)
echo "controller replay (f32, 2601 ticks at 1 kHz, 111 frames): $(( full - base )) instructions, $(( (full - base) / 2601 )) per tick on average"
base=$(count "$bin" 0 tick)
full=$(count "$bin" 20 tick)
echo "controller frame tick (f64, the control bench's, mid-approach): $(( (full - base) / 20 )) instructions"
