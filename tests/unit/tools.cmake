# The observation tools' pure parts (deploy/tools): base64, sample JSON,
# topic names and QoS, CDR round trip.
roundup_gtest(test_tools unit SOURCES unit/test_tools.cpp LIBS roundup_tools_lib)
