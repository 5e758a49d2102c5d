# roundup-echo, roundup-record, roundup-replay: observe and replay a run like
# any DDS system (docs/operations.md). One library, thin mains.
add_library(roundup_tools_lib STATIC topic_json.cpp tap.cpp echo.cpp record.cpp replay.cpp
  discovery_server.cpp)
target_include_directories(roundup_tools_lib PUBLIC .)
target_link_libraries(roundup_tools_lib PUBLIC roundup_dds PRIVATE roundup_world_core nlohmann_json::nlohmann_json)
roundup_warnings(roundup_tools_lib)

foreach(tool echo record replay discovery_server)
  string(REPLACE "_" "-" exe roundup-${tool})
  add_executable(${exe} ${tool}_main.cpp)
  target_link_libraries(${exe} PRIVATE roundup_tools_lib CLI11::CLI11)
  roundup_warnings(${exe})
endforeach()
