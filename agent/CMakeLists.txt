# roundup_control: the control law (pure). roundup_agent_core: the decision
# step (fusion -> allocation -> control), pure. roundup_agent_node: the DDS
# process around it. roundup-agent: a thin main.
add_library(roundup_control STATIC src/control.cpp)
target_include_directories(roundup_control PUBLIC include)
target_link_libraries(roundup_control PUBLIC roundup_common)
roundup_warnings(roundup_control)

add_library(roundup_agent_core STATIC src/decision.cpp src/search.cpp)
target_include_directories(roundup_agent_core PUBLIC include)
target_link_libraries(roundup_agent_core PUBLIC roundup_control roundup_allocator roundup_common)
roundup_warnings(roundup_agent_core)

add_library(roundup_agent_node STATIC src/agent_node.cpp)
target_link_libraries(roundup_agent_node PUBLIC roundup_agent_core roundup_dds)
roundup_warnings(roundup_agent_node)

add_executable(roundup-agent src/agent_main.cpp)
target_link_libraries(roundup-agent PRIVATE roundup_agent_node CLI11::CLI11)
roundup_warnings(roundup-agent)
