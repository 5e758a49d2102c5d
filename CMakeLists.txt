cmake_minimum_required(VERSION 3.22)
project(roundup VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the lockstep tick rate is a product feature.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(ROUNDUP_WERROR "Treat warnings as errors" OFF)
option(ROUNDUP_BUILD_TESTS "Build the tests" ON)
option(ROUNDUP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Sanitizer build types: cmake -DCMAKE_BUILD_TYPE=Asan (ASan+UBSan) or Tsan.
set(CMAKE_CXX_FLAGS_ASAN "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer")
set(CMAKE_CXX_FLAGS_TSAN "-O1 -g -fsanitize=thread")

# Warnings for our own targets (never for fastddsgen output).
function(roundup_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(ROUNDUP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(allocator)
add_subdirectory(agent)
add_subdirectory(target)
add_subdirectory(world)
add_subdirectory(deploy)

if(ROUNDUP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
