#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (a build dir of their own,
# build/fuzz, so the main gcc build is unaffected) and runs each for a
# bounded time from its corpus in tests/fuzz/corpus/<target>/ (new inputs go
# to build/fuzz/work/, the committed corpus is only read). Fails if a target
# crashes or breaks a property; the crashing input is left in build/fuzz/.
#   tests/fuzz/run.sh                 every target, FUZZ_SECONDS (30) each, the parser 2x
#   FUZZ_SECONDS=60 tests/fuzz/run.sh fuzz_claim
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out="$root/build/fuzz"
seconds=${FUZZ_SECONDS:-30}
cxx=${FUZZ_CXX:-clang++-14}
command -v "$cxx" >/dev/null || { echo "fuzz: $cxx not found (deploy/setup.sh installs clang-14)"; exit 1; }
cmake -S "$here" -B "$out" -DCMAKE_CXX_COMPILER="$cxx" >/dev/null
cmake --build "$out" -j1 >/dev/null
targets=("$@")
((${#targets[@]})) || targets=(fuzz_scenario fuzz_command fuzz_claim fuzz_perception fuzz_sensor fuzz_bid fuzz_clock)
for t in "${targets[@]}"; do
  corpus="$here/corpus/${t#fuzz_}"
  work="$out/work/${t#fuzz_}"
  mkdir -p "$work" "$corpus"
  s=$seconds
  [[ "$t" == fuzz_scenario ]] && s=$((2 * seconds))
  echo "fuzz: $t for ${s} s (corpus $corpus)"
  (cd "$out" && "./$t" -max_total_time="$s" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      "$work" "$corpus" 2>"$out/$t.log") || {
    echo "fuzz: $t FAILED; its log $out/$t.log ends with:"
    tail -n 30 "$out/$t.log"
    exit 1
  }
  grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$out/$t.log" | sed "s/^/  /"
done
echo "fuzz: every target ran without a crash"
