# Interoperability with a DDS implementation other than Fast DDS: Eclipse
# Cyclone DDS (Debian: cyclonedds-dev, cyclonedds-tools with idlc) reads
# roundup/state during a real run (tools_test.py case cyclone). Built only
# when Cyclone DDS is found; deploy/setup.sh installs it.
option(ROUNDUP_CYCLONE_INTEROP "Build and run the Cyclone DDS interoperability test" ON)
if(NOT ROUNDUP_CYCLONE_INTEROP)
  return()
endif()
find_package(CycloneDDS QUIET)
find_program(CYCLONE_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT CYCLONE_IDLC)
  message(STATUS "Cyclone DDS or its idlc not found: no interoperability test (apt install cyclonedds-dev cyclonedds-tools)")
  return()
endif()
enable_language(C)
set(cyc_dir ${CMAKE_CURRENT_BINARY_DIR}/cyclone-gen)
add_custom_command(
  OUTPUT ${cyc_dir}/roundup_xcdr1.c ${cyc_dir}/roundup_xcdr1.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_dir}
  COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/idl/roundup.idl -DOUT=${cyc_dir}/roundup_xcdr1.idl
          -P ${CMAKE_CURRENT_LIST_DIR}/xcdr1_idl.cmake
  COMMAND ${CYCLONE_IDLC} -o ${cyc_dir} ${cyc_dir}/roundup_xcdr1.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/roundup.idl ${CMAKE_CURRENT_LIST_DIR}/xcdr1_idl.cmake
  COMMENT "Cyclone idlc roundup.idl"
  VERBATIM)
add_executable(roundup-cyclone-state-reader ${CMAKE_CURRENT_LIST_DIR}/cyclone_state_reader.c
  ${cyc_dir}/roundup_xcdr1.c)
target_include_directories(roundup-cyclone-state-reader PRIVATE ${cyc_dir})
target_link_libraries(roundup-cyclone-state-reader PRIVATE CycloneDDS::ddsc m)
roundup_tools_test(cyclone 120)          # Cyclone DDS reads roundup/state during a run
