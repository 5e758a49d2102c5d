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
ctest --output-on-failure --timeout 600 -LE faults
# The failure-injection tests kill processes with SIGKILL. Fast DDS 2.9.1
# (Debian's build keeps its assertions) can then abort a surviving process on
# an assertion in PDP::check_remote_participant_liveliness, an upstream race
# on a dropped peer's lease timer: seen in about 1 kill run in 25
# (docs/design-notes.md "Failures and recovery"). A failing case runs once more.
ctest --output-on-failure --timeout 600 -L faults --repeat until-pass:2
if [[ "${ROUNDUP_SKIP_FUZZ:-0}" != 1 ]]; then
  bash ../tests/fuzz/run.sh
fi
