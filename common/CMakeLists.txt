# common/core (roundup_common): pure C++ shared by every part: parameters and
# scenario files, geometry, random numbers, smoothing, the unicycle motion
# model, message structs and their edge validation. No DDS, no logging.
add_library(roundup_common STATIC
  core/src/params.cpp
  core/src/scenario.cpp
  core/src/scenario_fields.cpp
  core/src/bezier.cpp
  core/src/kinematics.cpp
  core/src/validate.cpp)
target_include_directories(roundup_common PUBLIC core/include)
target_link_libraries(roundup_common PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
roundup_warnings(roundup_common)

# common/dds (roundup_dds): the process edge every binary shares: the Fast DDS
# participant and topics, message conversion, the run's start-up session,
# logging, the command line and the process lifecycle.
add_library(roundup_dds STATIC
  dds/src/node.cpp
  dds/src/node_peers.cpp
  dds/src/participant.cpp
  dds/src/topics.cpp
  dds/src/topic_qos.cpp
  dds/src/uav_id_filter.cpp
  dds/src/fastdds_fixes.cpp
  dds/src/fastdds_heartbeat_fix.cpp
  dds/src/fastdds_announce_fix.cpp
  dds/src/convert.cpp
  dds/src/logging.cpp
  dds/src/process.cpp
  dds/src/session.cpp)
target_include_directories(roundup_dds PUBLIC dds/include)
target_link_libraries(roundup_dds PUBLIC roundup_common roundup_idl spdlog::spdlog Threads::Threads ${CMAKE_DL_LIBS})
roundup_warnings(roundup_dds)
