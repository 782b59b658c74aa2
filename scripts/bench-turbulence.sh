#!/usr/bin/env bash
# Benchmark of the turbulence field's cost in the shipped 60 s HALE run (hale-turbulence):
# runs the whole `nansi run` (trim, field generation, 1200 coupled steps, outputs), reads the
# field's generation time from the run's summary.json and writes the figures to
# out/bench-turbulence/figures.txt (the run's own folder is out/bench-turbulence/run).
#   scripts/bench-turbulence.sh [THREADS]
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-2}
cargo build --release -p nansi-cli >/dev/null
out=out/bench-turbulence
mkdir -p "$out"
start=$(date +%s.%N)
./target/release/nansi run cases/hale-turbulence.toml --out "$out/run" --overwrite --quiet --threads "$threads"
end=$(date +%s.%N)
python3 - "$out" "$start" "$end" "$threads" <<'PY'
import json, sys
out, start, end, threads = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
s = json.load(open(f"{out}/run/summary.json"))
t = s["turbulence"]
whole = end - start
gen = t["field_generation_s"]
lines = [
    f"hale-turbulence, {threads} thread(s): field {t['field_nx']} x {t['field_ny']} samples x 3 components",
    f"field generation: {gen:.3f} s",
    f"run (summary wall_time_s, the generation included): {s['wall_time_s']:.1f} s, {s['steps_completed']} steps",
    f"whole command: {whole:.1f} s",
    f"generation / whole command: {100 * gen / whole:.2f} %",
]
open(f"{out}/figures.txt", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
