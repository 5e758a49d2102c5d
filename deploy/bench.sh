#!/usr/bin/env bash
# Lockstep tick rate of the default scenario over DDS, repeated: a 600-tick
# run (mission.min_pursuers = 9, so that no target is captured and the run
# lasts to t_max = 60 s) REPS times (default 5). Prints, per run, ticks/s and
# the CPU time of all 13 processes per tick of the run (bench.json
# cpu_ms_per_tick: from the first status to the last, start-up and outputs
# left out). The machine's speed varies from run to run (a contended host
# shows as more CPU per tick for the same work): compare medians, and run two
# builds in turn (ROUNDUP_BIN=DIR picks the binaries) rather than one after
# the other. Extra arguments go to roundup-launch (e.g. --set KEY=VALUE).
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-5}
shift || true
bin=${ROUNDUP_BIN:-build/bin}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for i in $(seq "$reps"); do
  "$bin/roundup-launch" deploy/scenarios/dispersed-mixed.yaml --bench --quiet --domain "${ROUNDUP_DOMAIN:-18}" \
    --out "$out/run" --set mission.min_pursuers=9 --set time.t_max=60 "$@" >/dev/null 2>&1 || true
  python3 - "$out/run" <<'PY'
import json, sys
d = sys.argv[1]
b = json.load(open(d + "/bench.json"))
s = json.load(open(d + "/summary.json"))
print("ticks %d  ticks/s %.0f  CPU ms per tick %.2f  discovery %.2f s  max RSS %.1f MB"
      % (s["ticks"], s["ticks_per_second"], b.get("cpu_ms_per_tick", float("nan")), b["discovery_s"],
         b["max_rss_mb"]))
PY
done
