# The paper's study (Li et al. 2024, Figure 14): 9 mission UAVs vs 3 targets,
# group escape (two targets in formation, one alone), no obstacles; arena 200
# m, dt 0.1 s, T_max 60 s, starts in [20,180]^2.
# Every other parameter takes its default (docs/parameters.md).
name: group-free
seed: 1
target:
  escape: group
  groups: [2, 1]
obstacles:
  static_count: 0
  dynamic_count: 0
