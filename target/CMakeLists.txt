# roundup_escape: the target's escape behaviour (pure). roundup_target_node:
# the DDS process around it. roundup-target: a thin main.
add_library(roundup_escape STATIC src/escape.cpp)
target_include_directories(roundup_escape PUBLIC include)
target_link_libraries(roundup_escape PUBLIC roundup_common roundup_control)
roundup_warnings(roundup_escape)

add_library(roundup_target_node STATIC src/target_node.cpp)
target_link_libraries(roundup_target_node PUBLIC roundup_escape roundup_dds)
roundup_warnings(roundup_target_node)

add_executable(roundup-target src/target_main.cpp)
target_link_libraries(roundup-target PRIVATE roundup_target_node CLI11::CLI11)
roundup_warnings(roundup-target)
