# The fix for Fast DDS 2.9.1's lease-check race (common/src/fastdds_fixes.cpp):
# in-process participants on a domain of the test's own (label `system`;
# ctest runs them one at a time, deploy/test.sh).
roundup_gtest(test_fastdds_fixes system SOURCES system/test_fastdds_fixes.cpp LIBS roundup_dds)
