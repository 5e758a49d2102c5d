#!/usr/bin/env bash
# Compares two builds' roundup-sim on the paper's 12 scenarios x 3 methods x
# seeds 1-3: a refactor must leave every run byte for byte the same.
#   deploy/behaviour-check.sh OLD_BIN_DIR NEW_BIN_DIR [OUT_DIR]
# Compares trajectories.csv, obstacles.csv, events.ndjson, both SVG figures,
# scenario.yaml and summary.json (less its wall-clock fields); prints each
# file that differs and exits 1 if any does.
set -uo pipefail
if (($# < 2)); then
  echo "usage: deploy/behaviour-check.sh OLD_BIN_DIR NEW_BIN_DIR [OUT_DIR]" >&2
  exit 2
fi
old=$1 new=$2
out=${3:-$(mktemp -d)}
scenarios=$(cd "$(dirname "$0")/scenarios" && pwd)
for b in "$old" "$new"; do
  [[ -x $b/roundup-sim ]] || { echo "behaviour-check: no roundup-sim in $b" >&2; exit 2; }
done

run_all() {  # BIN DIR
  for f in "$scenarios"/{dispersed,formation,group}-{free,static,dynamic,mixed}.yaml; do
    for m in hungarian auction greedy; do
      for seed in 1 2 3; do
        "$1/roundup-sim" "$f" --seed "$seed" --method "$m" --out "$2/$(basename "$f" .yaml)-$m-$seed" >/dev/null 2>&1
        echo "$(basename "$f" .yaml) $m $seed exit $?"
      done
    done
  done >"$2/exit-codes.txt"
}

same_summary() {  # A B: summary.json equal apart from wall-clock figures
  python3 - "$1" "$2" <<'PY'
import json, sys
WALL = ("wall", "tick_rate", "ticks_per", "cpu", "rss", "started", "host", "pid")
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not any(w in k for w in WALL)}
    return [strip(x) for x in o] if isinstance(o, list) else o
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
sys.exit(0 if a == b else 1)
PY
}

mkdir -p "$out/old" "$out/new"
run_all "$old" "$out/old"
run_all "$new" "$out/new"
differ=0 runs=0
cmp -s "$out/old/exit-codes.txt" "$out/new/exit-codes.txt" || { echo "differ: exit codes"; differ=1; }
for d in "$out"/old/*/; do
  run=$(basename "$d")
  runs=$((runs + 1))
  for f in trajectories.csv obstacles.csv events.ndjson trajectories.svg snapshots.svg scenario.yaml; do
    [[ -f $d/$f ]] || continue
    cmp -s "$d/$f" "$out/new/$run/$f" || { echo "differ: $run/$f"; differ=1; }
  done
  same_summary "$d/summary.json" "$out/new/$run/summary.json" || { echo "differ: $run/summary.json"; differ=1; }
done
if ((differ)); then
  echo "behaviour-check: $runs runs compared, some outputs differ (both sets are in $out)"
  exit 1
fi
echo "behaviour-check: $runs runs compared, every output identical"
