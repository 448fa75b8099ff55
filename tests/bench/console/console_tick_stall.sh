#!/usr/bin/env bash
# Benchmark (not a ctest test; docs/console.md "Where it runs"): does a console
# command that runs to its instruction budget delay the control loop's ticks?
# Runs a real-time `bws simulate --lift constant --console`, sends ten
# `while true do end` 0.3 s apart from 4 s through `bws console`, and prints the
# longest tick and the overruns of every second from BWS_LOOP.
#   tests/bench/console/console_tick_stall.sh [BWS] [OUT_DIR]
set -euo pipefail
bws=${1:-build/release/engine/app/bws}
out=${2:-$(mktemp -d /tmp/bws-console-stall.XXXXXX)}
"$bws" simulate --realtime --lift constant --duration 12 --console --out "$out" > "$out/simulate.out" 2>&1 &
pid=$!
session=""
for _ in $(seq 1 100); do
  session=$(ls -d "$out"/*/ 2>/dev/null | head -1 || true)
  [ -n "$session" ] && [ -S "$session/console.sock" ] && break
  sleep 0.1
done
[ -S "$session/console.sock" ] || { echo "console_tick_stall: no console socket under $out" >&2; kill "$pid"; exit 1; }
sleep 4
{ for _ in $(seq 1 10); do echo 'while true do end'; sleep 0.3; done; echo quit; } | "$bws" console "$session" > "$out/console.out" 2>&1
wait "$pid"
echo "session: $session"
echo "budget errors replied: $(grep -c 'instruction budget' "$out/console.out")"
echo "second  overruns_total  tick_max_ms  lateness_max_ms"
awk -F, 'NR > 1 { printf "%6.0f  %14d  %11.2f  %15.2f\n", $1 / 1e6, $4, $8 / 1e3, $7 / 1e3 }' "$session/csv/BWS_LOOP.csv"
