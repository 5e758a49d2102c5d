# The fix for Fast DDS 2.9.1's lease-check race (common/dds/src/fastdds_fixes.cpp):
# in-process participants on a domain of the test's own (label `system`;
# ctest runs them one at a time, deploy/test.sh).
roundup_gtest(test_fastdds_fixes system SOURCES system/test_fastdds_fixes.cpp LIBS roundup_dds)

# Every executable that creates a DDS participant must carry the fix: the
# replacement has to be in its dynamic symbol table for libfastrtps's calls
# to land on it (nm -D lists it).
set(ROUNDUP_DDS_EXECUTABLES roundup-world roundup-agent roundup-target roundup-launch roundup-echo
  roundup-record roundup-replay roundup-forge roundup-discovery-server)
set(ROUNDUP_DDS_EXE_FILES "")
foreach(exe ${ROUNDUP_DDS_EXECUTABLES})
  list(APPEND ROUNDUP_DDS_EXE_FILES $<TARGET_FILE:${exe}>)
endforeach()
add_test(NAME system.fastdds_fix_in_every_dds_binary
  COMMAND sh -c "for b in \"$@\"; do nm -D --defined-only \"$b\" | grep -q _ZN8eprosima8fastrtps4rtps3PDP35check_remote_participant_livelinessEPNS1_20ParticipantProxyDataE || { echo \"$b does not carry the lease-check fix (common/dds/src/fastdds_fixes.cpp)\"; exit 1; }; echo \"$b: fix in place\"; done" sh ${ROUNDUP_DDS_EXE_FILES})
set_tests_properties(system.fastdds_fix_in_every_dds_binary PROPERTIES LABELS system TIMEOUT 60)
