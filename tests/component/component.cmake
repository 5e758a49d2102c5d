# Component tests (label `component`): one process's core driven with
# scripted inputs or the in-memory lockstep bus, no DDS.
#  - test_decision.cpp: AgentCore::step (agreement, tick 0, lone pursuer,
#    search ring, greedy, finite/bounded commands on random frames)
#  - test_sim_runner.cpp: run_in_process on deploy/scenarios/smoke.yaml
#  - test_experiment.cpp: roundup-experiment's Wilson interval, table, runner
roundup_gtest(test_component component
  SOURCES component/test_decision.cpp component/test_sim_runner.cpp component/test_experiment.cpp
  LIBS roundup_agent_core roundup_sim_lib roundup_experiment_lib nlohmann_json::nlohmann_json roundup_test_support)
