#!/usr/bin/env bash
# Sets up (deploy/setup.sh) and runs every test: unit, component and
# multi-process (ctest), then the fuzzers for a bounded time
# (tests/fuzz/run.sh, about 4 minutes; ROUNDUP_SKIP_FUZZ=1 skips them).
# Extra arguments go to ctest (e.g. -L unit) and skip the fuzzers.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ "${ROUNDUP_SKIP_SETUP:-0}" == 1 ]] || bash deploy/setup.sh
cd build
# The multi-process tests start 13 processes each: run them one at a time.
if (($#)); then
  ctest --output-on-failure --timeout 600 "$@"
  exit
fi
ctest --output-on-failure --timeout 600
if [[ "${ROUNDUP_SKIP_FUZZ:-0}" != 1 ]]; then
  bash ../tests/fuzz/run.sh
fi
