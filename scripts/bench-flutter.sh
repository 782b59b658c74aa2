#!/usr/bin/env bash
# Benchmark of the HALE flutter sweep, whole command, side by side with another build (e.g.
# main's binary copied aside before a change): the shipped cases/hale-flutter.toml (its own
# 8 speeds), the issue's 30 speeds with a new nonlinear equilibrium (gravity on) at each,
# 6:23.4:0.6, and the 30 speeds 6:35:1, of which the 12 above 23 m/s fail (the 4 deg level-flight
# equilibrium is not found there).
# Wall time of the whole command and where it went (the sweep's --json timing), written to
# out/bench-flutter/figures.txt.
#   scripts/bench-flutter.sh [OTHER_NANSI]    (default: ./nansi-main when it exists)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p nansi-cli
ours=${CARGO_TARGET_DIR:-target}/release/nansi
other=${1:-./nansi-main}
out=out/bench-flutter
mkdir -p "$out"
bins=("$ours")
[ -x "$other" ] && bins+=("$other")
: > "$out/figures.txt"
for speeds in case 6:23.4:0.6 6:35:1; do
  for b in "${bins[@]}"; do
    args=(flutter cases/hale-flutter.toml --json)
    [ "$speeds" != case ] && args+=(--speeds "$speeds")
    start=$(date +%s.%N)
    "$b" "${args[@]}" > "$out/run.json" 2>/dev/null || true
    end=$(date +%s.%N)
    python3 - "$out/run.json" "$start" "$end" "$b" "$speeds" >> "$out/figures.txt" <<'PY'
import json, sys
path, start, end, binary, speeds = sys.argv[1:]
d = json.load(open(path))
n = len(d["speeds_m_s"])
load = open("/proc/loadavg").read().split()[0]
print(f"hale-flutter {speeds} ({n} speeds, {len(d['failures'])} failed), {binary}, load {load}: "
      f"{float(end) - float(start):.2f} s whole command; equilibria {d['time_equilibria_s']:.2f} s, "
      f"linearisation {d['time_linearisation_s']:.2f} s, eigenvalues {d['time_eigenvalues_s']:.2f} s, "
      f"flutter {d['flutter_speed_m_s']} m/s")
PY
  done
done
cat "$out/figures.txt"
