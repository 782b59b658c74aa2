#!/usr/bin/env bash
# Whole-run benchmark of shipped coupled examples (issue 9): `nansi run` of each case, whole
# command, with this build and, side by side on the same machine, another build (e.g. the
# landed main's binary copied aside before a change), and the split of the run's time from its
# summary.json. Writes out/bench-runs/figures.md (a Markdown table) and prints it.
#   scripts/bench-runs.sh [OTHER_NANSI] [CASE ...]   (default cases: goland-gust hale-gust hale;
#                                                     OTHER_NANSI "" or missing: this build only)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p nansi-cli
ours=${CARGO_TARGET_DIR:-target}/release/nansi
other=${1:-}
shift || true
cases=("$@")
[ ${#cases[@]} -eq 0 ] && cases=(goland-gust hale-gust hale)
out=out/bench-runs
mkdir -p "$out"
bins=("$ours")
[ -n "$other" ] && [ -x "$other" ] && bins+=("$other")
{
  echo "| case | binary | wall, whole command [s] | steps | time split (summary.json) | load average |"
  echo "|---|---|---:|---:|---|---:|"
} > "$out/figures.md"
for c in "${cases[@]}"; do
  for b in "${bins[@]}"; do
    dir="$out/$c-$(basename "$b")"
    start=$(date +%s.%N)
    "$b" run "cases/$c.toml" --out "$dir" --overwrite > /dev/null 2> "$dir.log" || true
    end=$(date +%s.%N)
    python3 - "$dir/summary.json" "$start" "$end" "$b" "$c" >> "$out/figures.md" <<'PY'
import json, sys
path, start, end, binary, case = sys.argv[1:]
d = json.load(open(path))
split = ", ".join(f"{k.removeprefix('time_fraction_')} {100 * v:.1f} %"
                  for k, v in d.items() if k.startswith("time_fraction_") and isinstance(v, float))
load = open("/proc/loadavg").read().split()[0]
print(f"| {case} | {binary} | {float(end) - float(start):.1f} | {d.get('steps_completed')} | "
      f"{split or '-'} | {load} |")
PY
  done
done
cat "$out/figures.md"
