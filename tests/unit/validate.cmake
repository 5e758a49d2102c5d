# Edge validation of samples (common/validate) and roundup-launch's fault
# specs (deploy/launch/faults), World::rejoin and a stalled process's
# dds::StillHere: pure unit tests (StillHere lives in the DDS library, but
# is logic only).
roundup_gtest(test_validate unit SOURCES unit/test_validate.cpp LIBS roundup_common roundup_test_support)
roundup_gtest(test_faults unit SOURCES unit/test_faults.cpp LIBS roundup_launch_lib)
roundup_gtest(test_rejoin unit SOURCES unit/test_rejoin.cpp LIBS roundup_world_core roundup_dds)
