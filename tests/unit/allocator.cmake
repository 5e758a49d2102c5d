# Allocator unit tests: exact assignment vs brute force and min-cost flow,
# clustering / escape modes, capacities, ring slots, hysteresis, greedy
# baseline, perception fusion.
roundup_gtest(test_allocator unit
  SOURCES unit/test_assignment.cpp unit/test_allocation.cpp unit/test_fusion.cpp
    unit/test_auction.cpp
  LIBS roundup_allocator roundup_test_support)

# The agent's peer inbox: which peers' tick k-1 messages a UAV waits for,
# the clock it acts on, the latest-per-peer buffers (no DDS).
roundup_gtest(test_peer_inbox unit SOURCES unit/test_peer_inbox.cpp LIBS roundup_agent_core)

# The relay table of a range-limited swarm: newest wins, ageing, one entry
# per pursuer and target, one hop per tick across a split radio graph.
roundup_gtest(test_relay_table unit SOURCES unit/test_relay_table.cpp LIBS roundup_agent_core)
