#!/usr/bin/env bash
# The scaling benchmark (docs/benchmarks.md "Scaling"): 13, 25, 41, 66 and
# 131 DDS processes on this host, one lockstep and one realtime run each.
# Takes about 15 minutes with every size; both cores are busy throughout, so
# run nothing else meanwhile. Options: deploy/bench_scale.py --help.
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 deploy/bench_scale.py "$@"
