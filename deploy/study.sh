#!/usr/bin/env bash
# The study of docs/results.md, reproducible: the paper's 12 scenarios x
# {hungarian, auction, greedy} x 100 seeds, the smoothing question, the
# robustness rows, the limited radio (range 80/50/30 m, loss 0/20 %), and the
# figures (SVG + PNG) of seed 1 of every scenario.
#
#   deploy/study.sh [OUT]          (default OUT = runs/study; needs a build)
#   SEEDS=20 ROBUST_SEEDS=10 deploy/study.sh runs/quick
#   ROUNDUP_BIN=DIR deploy/study.sh   (binaries from DIR instead of build/bin)
#
# Writes OUT/{main,smoothing,robustness,radio}/{results.csv,results.md,success.svg}
# and OUT/figures/<scenario>/ (a roundup-sim run with its trajectories and
# snapshots) plus PNGs of both figures next to the SVGs (rsvg-convert).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${ROUNDUP_BIN:-build/bin}
out=${1:-runs/study}
seeds=${SEEDS:-100}
robust_seeds=${ROBUST_SEEDS:-30}
radio_seeds=${RADIO_SEEDS:-$seeds}
for b in roundup-experiment roundup-sim; do
  [[ -x $bin/$b ]] || { echo "study: $bin/$b is missing: run deploy/setup.sh first" >&2; exit 2; }
done
command -v rsvg-convert >/dev/null || { echo "study: rsvg-convert is missing (package librsvg2-bin; deploy/setup.sh installs it)" >&2; exit 2; }
paper=()
for e in dispersed formation group; do
  for o in free static dynamic mixed; do paper+=("deploy/scenarios/$e-$o.yaml"); done
done

echo "study: 1/5 the 12 scenarios x 3 methods x $seeds seeds" >&2
$bin/roundup-experiment "${paper[@]}" --seeds "$seeds" --out "$out/main" > /dev/null

echo "study: 2/5 smoothing: formation escape, raw vs online Bezier smoothing" >&2
$bin/roundup-experiment deploy/scenarios/formation-{free,static,dynamic,mixed}.yaml \
  --methods hungarian,greedy --seeds "$seeds" \
  --variant "raw:control.smoothing=false" --variant "smoothed:control.smoothing=true" \
  --out "$out/smoothing" > /dev/null

echo "study: 3/5 robustness rows (hungarian, $robust_seeds seeds)" >&2
$bin/roundup-experiment "${paper[@]}" --methods hungarian --seeds "$robust_seeds" \
  --variant "target-speed-0.5:target.v_max=5" \
  --variant "target-speed-0.6:target.v_max=6" \
  --variant "target-speed-0.8:target.v_max=8" \
  --variant "sensing-40:uav.sensing_range=40" \
  --variant "sensing-60:uav.sensing_range=60" \
  --variant "sensing-100:uav.sensing_range=100" \
  --variant "15-vs-5:uav.count=15;target.count=5;target.groups=[3,2]" \
  --variant "deadline-120:time.t_max=120" \
  --out "$out/robustness" > /dev/null

# Unlimited lossless radio is the main rows' cell; here the other seven.
echo "study: 4/5 limited radio: comm range x loss (hungarian, auction, $radio_seeds seeds)" >&2
$bin/roundup-experiment "${paper[@]}" --methods hungarian,auction --seeds "$radio_seeds" \
  --variant "range-inf-loss-20:uav.comm_loss=0.2" \
  --variant "range-80:uav.comm_range=80" \
  --variant "range-80-loss-20:uav.comm_range=80;uav.comm_loss=0.2" \
  --variant "range-50:uav.comm_range=50" \
  --variant "range-50-loss-20:uav.comm_range=50;uav.comm_loss=0.2" \
  --variant "range-30:uav.comm_range=30" \
  --variant "range-30-loss-20:uav.comm_range=30;uav.comm_loss=0.2" \
  --out "$out/radio" > /dev/null

echo "study: 5/5 figures (seed 1 of every scenario, hungarian)" >&2
for s in "${paper[@]}"; do
  name=$(basename "$s" .yaml)
  dir="$out/figures/$name"
  $bin/roundup-sim "$s" --seed 1 --out "$dir" > /dev/null || true   # a failed mission still has its figures
  rsvg-convert -w 1000 "$dir/trajectories.svg" -o "$dir/trajectories.png"
  rsvg-convert -w 1400 "$dir/snapshots.svg" -o "$dir/snapshots.png"
done
for part in main smoothing robustness radio; do
  rsvg-convert -w 1400 "$out/$part/success.svg" -o "$out/$part/success.png"
done
echo "study: done; tables in $out/*/results.md, figures in $out/figures/" >&2
