# roundup_world_core: physics, obstacles, sensors, referee, run record and
# figures (pure). roundup_world_node: the DDS process. roundup-world: main.
add_library(roundup_world_core STATIC
  src/world.cpp
  src/referee.cpp
  src/report.cpp)
target_include_directories(roundup_world_core PUBLIC include)
target_link_libraries(roundup_world_core PUBLIC roundup_common PRIVATE roundup_allocator nlohmann_json::nlohmann_json)
roundup_warnings(roundup_world_core)

add_library(roundup_world_node STATIC src/world_node.cpp)
target_link_libraries(roundup_world_node PUBLIC roundup_world_core roundup_dds
  PRIVATE nlohmann_json::nlohmann_json)
roundup_warnings(roundup_world_node)

add_executable(roundup-world src/world_main.cpp)
target_link_libraries(roundup-world PRIVATE roundup_world_node CLI11::CLI11)
roundup_warnings(roundup-world)
