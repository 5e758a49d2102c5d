# The paper's study (Li et al. 2024, Figure 15): 9 mission UAVs vs 3 targets,
# group escape (two targets in formation, one alone), 5 static obstacles (r 10
# m); arena 200 m, dt 0.1 s, T_max 60 s, starts in [20,180]^2.
# Every other parameter takes its default (docs/parameters.md).
name: group-static
seed: 1
target:
  escape: group
  groups: [2, 1]
obstacles:
  static_count: 5
  dynamic_count: 0
