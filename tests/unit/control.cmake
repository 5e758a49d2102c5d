# Control law (agent) and escape behaviour (target): pure unit tests.
roundup_gtest(test_control unit SOURCES unit/test_control.cpp unit/test_escape.cpp unit/test_search.cpp
  LIBS roundup_control roundup_escape roundup_agent_core roundup_world_core roundup_test_support)
