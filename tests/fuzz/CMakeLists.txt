# libFuzzer targets for the scenario parser and every sample validator.
# A project of its own, built with clang (tests/fuzz/run.sh), so that the
# main gcc build is unaffected:
#   cmake -S tests/fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++-14
# The targets compile the pure sources they test (common/core/src) directly.
cmake_minimum_required(VERSION 3.16)
project(roundup_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

set(ROOT ${CMAKE_CURRENT_LIST_DIR}/../..)
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

add_library(fuzz_common STATIC ${ROOT}/common/core/src/params.cpp ${ROOT}/common/core/src/scenario.cpp ${ROOT}/common/core/src/scenario_fields.cpp
  ${ROOT}/common/core/src/validate.cpp)
# The builders the unit tests share (tests/support/roundup_test/samples.hpp, no gtest).
target_include_directories(fuzz_common PUBLIC ${ROOT}/common/core/include ${ROOT}/tests/support)
target_link_libraries(fuzz_common PUBLIC Eigen3::Eigen yaml-cpp)
# Instrumented for coverage (no main: the fuzzer's).
target_compile_options(fuzz_common PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)

add_executable(fuzz_scenario fuzz_scenario.cpp)
target_compile_options(fuzz_scenario PRIVATE ${FUZZ_FLAGS})
target_link_options(fuzz_scenario PRIVATE ${FUZZ_FLAGS})
target_link_libraries(fuzz_scenario PRIVATE fuzz_common)

foreach(kind command claim perception sensor bid clock)
  add_executable(fuzz_${kind} fuzz_validate.cpp)
  target_compile_definitions(fuzz_${kind} PRIVATE FUZZ_${kind})
  target_compile_options(fuzz_${kind} PRIVATE ${FUZZ_FLAGS})
  target_link_options(fuzz_${kind} PRIVATE ${FUZZ_FLAGS})
  target_link_libraries(fuzz_${kind} PRIVATE fuzz_common)
endforeach()
