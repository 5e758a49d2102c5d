# roundup-launch: spawns and supervises the processes of one run.
add_library(roundup_launch_lib STATIC launcher.cpp launch_plan.cpp run_env.cpp observer.cpp supervisor.cpp
  child.cpp shm.cpp outcome.cpp run_summary.cpp faults.cpp fault_log.cpp)
target_include_directories(roundup_launch_lib PUBLIC .)
# roundup_world_core: the launcher checks that the starts fit before spawning.
target_link_libraries(roundup_launch_lib PUBLIC roundup_dds PRIVATE roundup_world_core nlohmann_json::nlohmann_json)
roundup_warnings(roundup_launch_lib)

add_executable(roundup-launch launch_main.cpp)
target_link_libraries(roundup-launch PRIVATE roundup_launch_lib CLI11::CLI11)
roundup_warnings(roundup-launch)

# roundup-sim: the same cores in one process (in-memory lockstep bus).
add_library(roundup_sim_lib STATIC sim_runner.cpp)
target_include_directories(roundup_sim_lib PUBLIC .)
target_link_libraries(roundup_sim_lib PUBLIC roundup_world_core roundup_agent_core roundup_escape
  PRIVATE nlohmann_json::nlohmann_json)
roundup_warnings(roundup_sim_lib)

add_executable(roundup-sim sim_main.cpp)
target_link_libraries(roundup-sim PRIVATE roundup_sim_lib roundup_common CLI11::CLI11)
roundup_warnings(roundup-sim)

# roundup-experiment: the study (scenarios x variants x methods x seeds) on threads.
add_library(roundup_experiment_lib STATIC experiment.cpp)
target_include_directories(roundup_experiment_lib PUBLIC .)
target_link_libraries(roundup_experiment_lib PUBLIC roundup_sim_lib roundup_common
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
roundup_warnings(roundup_experiment_lib)

add_executable(roundup-experiment experiment_main.cpp)
target_link_libraries(roundup-experiment PRIVATE roundup_experiment_lib CLI11::CLI11)
roundup_warnings(roundup-experiment)
