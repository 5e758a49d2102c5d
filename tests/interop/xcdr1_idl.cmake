# idl/roundup.idl as Cyclone DDS reads what Fast DDS 2.9.1 writes: every
# @appendable struct declared @final. fastddsgen 2.3 serializes every type
# as XCDR1, where an appendable struct has no header and its bytes are
# those of a final one; Cyclone DDS 0.10 accepts XCDR1 only for final
# types. Field names, order, types and keys are untouched.
#   cmake -DIN=roundup.idl -DOUT=roundup_xcdr1.idl -P xcdr1_idl.cmake
file(READ "${IN}" text)
string(REPLACE "@appendable" "@final" text "${text}")
file(WRITE "${OUT}" "${text}")
