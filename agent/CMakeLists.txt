# roundup_control: the control law (pure). roundup_agent_core: the decision
# step (fusion -> allocation -> control), pure. roundup_agent_node: the DDS
# process around it. roundup-agent: a thin main.
add_library(roundup_control STATIC src/control.cpp src/control_law.cpp src/slot_tracking.cpp
  src/obstacle_model.cpp src/safety_rollout.cpp src/step_rule.cpp src/safety_filter.cpp src/turn_commitment.cpp)
target_include_directories(roundup_control PUBLIC include)
target_link_libraries(roundup_control PUBLIC roundup_common)
roundup_warnings(roundup_control)

add_library(roundup_agent_core STATIC src/decision.cpp src/search.cpp src/peer_inbox.cpp src/relay_table.cpp)
target_include_directories(roundup_agent_core PUBLIC include)
target_link_libraries(roundup_agent_core PUBLIC roundup_control roundup_allocator roundup_common)
roundup_warnings(roundup_agent_core)

add_library(roundup_agent_node STATIC src/agent_node.cpp)
target_link_libraries(roundup_agent_node PUBLIC roundup_agent_core roundup_dds)
roundup_warnings(roundup_agent_node)

add_executable(roundup-agent src/agent_main.cpp)
target_link_libraries(roundup-agent PRIVATE roundup_agent_node CLI11::CLI11)
roundup_warnings(roundup-agent)
