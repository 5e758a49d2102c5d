# The paper's study (Li et al. 2024, Figure 5): 9 mission UAVs vs 3 targets,
# dispersed escape (each target flees its own way), no obstacles; arena 200 m,
# dt 0.1 s, T_max 60 s, starts in [20,180]^2.
# Every other parameter takes its default (docs/parameters.md).
name: dispersed-free
seed: 1
target:
  escape: dispersed
obstacles:
  static_count: 0
  dynamic_count: 0
