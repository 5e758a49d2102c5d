# A short test scenario for quick multi-process runs: 3 mission UAVs round
# up 1 target in the middle of the arena, no obstacles, 60 s at most.
# Every parameter not listed takes its default (docs/parameters.md).
name: smoke
seed: 1
time:
  t_max: 60
start:
  min: 60
  max: 140
uav:
  count: 3
target:
  count: 1
obstacles:
  static_count: 0
  dynamic_count: 0
