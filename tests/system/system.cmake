# Multi-process tests (label `system`): tests/system/launch_test.py runs the
# real roundup-launch (world, mission UAVs, targets as processes over Fast
# DDS) and roundup-sim, and checks exit codes, summary.json, the output
# files, that no process is left and that no shared-memory file of the run's
# DDS domain stays in /dev/shm. Each test picks its own DDS domains from its
# index and the driver's pid. RUN_SERIAL: each one spawns many processes.
# The three drivers (launch_test.py, tools_test.py, fault_test.py) share
# tests/system/harness.py: arguments, domains, processes, cleanup checks.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(ROUNDUP_SYSTEM_DRIVER ${CMAKE_CURRENT_LIST_DIR}/launch_test.py)
set(ROUNDUP_SYSTEM_INDEX 0)

# roundup_system_test(CASE TIMEOUT_S): one case of launch_test.py.
function(roundup_system_test case timeout)
  math(EXPR index "${ROUNDUP_SYSTEM_INDEX} + 1")
  set(ROUNDUP_SYSTEM_INDEX ${index} PARENT_SCOPE)
  add_test(NAME system.${case}
    COMMAND ${Python3_EXECUTABLE} ${ROUNDUP_SYSTEM_DRIVER} ${case}
      --index ${index}
      --launch $<TARGET_FILE:roundup-launch>
      --sim $<TARGET_FILE:roundup-sim>
      --scenarios ${PROJECT_SOURCE_DIR}/deploy/scenarios
      --out ${CMAKE_CURRENT_BINARY_DIR}/system-out/${case})
  set_tests_properties(system.${case} PROPERTIES
    LABELS system TIMEOUT ${timeout} RUN_SERIAL TRUE)
endfunction()

roundup_system_test(smoke 120)        # smoke.yaml lockstep: outputs, CSV, SVG
roundup_system_test(bench 120)        # --bench: bench.json, the --sched policy each process ran with
roundup_system_test(default 180)      # dispersed-mixed.yaml (9 vs 3, obstacles), claim agreement
roundup_system_test(realtime 120)     # realtime clock, time_scale 4
roundup_system_test(lone_pursuer 120) # one mission UAV, both clocks: no Fast DDS abort
roundup_system_test(equivalence 300)  # roundup-sim == roundup-launch (smoke, formation-free seed 2, group-mixed seed 3 auction, range and loss, range with auction)
roundup_system_test(bad_input 120)    # exit 2, the key named, nothing spawned
roundup_system_test(greedy 180)       # --method greedy over DDS
roundup_system_test(ctrl_c 120)       # SIGINT during a realtime run
roundup_system_test(killed_launcher 150) # kill -9 of the launcher: children exit, the next run cleans /dev/shm
roundup_system_test(parallel 240)     # two runs at once on two domains
roundup_system_test(realtime_limited_sensing 150)  # realtime, sensing 40 m: fusion, agents agree
roundup_system_test(auction 180)      # --method auction (group-free): bids over roundup/bid

# The observation and deployment tools (tools_test.py): roundup-echo,
# --profile with deploy/qos, --discovery-server, roundup-record/-replay.
set(ROUNDUP_TOOLS_DRIVER ${CMAKE_CURRENT_LIST_DIR}/tools_test.py)
function(roundup_tools_test case timeout)
  math(EXPR index "${ROUNDUP_SYSTEM_INDEX} + 1")
  set(ROUNDUP_SYSTEM_INDEX ${index} PARENT_SCOPE)
  add_test(NAME system.tools.${case}
    COMMAND ${Python3_EXECUTABLE} ${ROUNDUP_TOOLS_DRIVER} ${case}
      --index ${index}
      --bin $<TARGET_FILE_DIR:roundup-launch>
      --scenarios ${PROJECT_SOURCE_DIR}/deploy/scenarios
      --qos ${PROJECT_SOURCE_DIR}/deploy/qos
      --out ${CMAKE_CURRENT_BINARY_DIR}/system-out/tools-${case})
  set_tests_properties(system.tools.${case} PROPERTIES
    LABELS system TIMEOUT ${timeout} RUN_SERIAL TRUE)
endfunction()

roundup_tools_test(echo 120)             # --list, TOPIC, --hz during a realtime smoke run
roundup_tools_test(profiles 120)         # udp-only.xml: no shm; default.xml: shm; bad profile: exit 2
roundup_tools_test(discovery_server 120) # --discovery-server: clients only, seen through the server
roundup_tools_test(record_replay 180)    # record == trajectories.csv, replay re-recorded equal, --render
# Network namespaces (root only, else skipped): world / agents / target on
# three "hosts" over UDP, plain and with 20 ms delay + 5 % loss (tc netem;
# nftables loss alone where the kernel has no netem).
roundup_tools_test(netns 240)
set_tests_properties(system.tools.netns PROPERTIES SKIP_RETURN_CODE 77)
