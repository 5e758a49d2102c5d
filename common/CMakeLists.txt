# roundup_common: pure C++ (parameters, scenario files, geometry, random
# numbers, smoothing, the unicycle motion model). roundup_dds: the Fast DDS layer every process shares.
add_library(roundup_common STATIC
  src/params.cpp
  src/scenario.cpp
  src/bezier.cpp
  src/kinematics.cpp
  src/validate.cpp)
target_include_directories(roundup_common PUBLIC include)
target_link_libraries(roundup_common PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
roundup_warnings(roundup_common)

add_library(roundup_dds STATIC
  src/dds_node.cpp
  src/fastdds_fixes.cpp
  src/dds_convert.cpp
  src/logging.cpp
  src/process.cpp
  src/session.cpp)
target_include_directories(roundup_dds PUBLIC include)
target_link_libraries(roundup_dds PUBLIC roundup_common roundup_idl spdlog::spdlog Threads::Threads ${CMAKE_DL_LIBS})
roundup_warnings(roundup_dds)
