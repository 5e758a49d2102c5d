# roundup-forge: a misbehaving participant publishing invalid samples into a
# run (tests of the edge validation, tests/system/fault_test.py).
add_executable(roundup-forge forge_main.cpp)
target_link_libraries(roundup-forge PRIVATE roundup_dds CLI11::CLI11)
roundup_warnings(roundup-forge)
