# Run after fastddsgen: make register<IDL>Types() run its body once.
#
# fastddsgen 2.3 calls register<IDL>Types() from the constructor of every
# generated type (Vec2 included), and that function looks up and re-adds the
# type objects of every type of the file by name each time. In a 9 vs 3 run
# that cost the world ~30 ms per tick (perf: memcmp and
# TypeObjectFactory::get_type_identifier). This wraps the body in
# std::call_once; nothing else in the generated code changes.
#   cmake -DFILE=<gen>/roundupTypeObject.cxx -DSTEM=roundup -P patch_typeobject.cmake
file(READ "${FILE}" text)
set(fn "register${STEM}Types")
string(FIND "${text}" "void ${fn}()\n{" at)
if(at EQUAL -1)
  message(WARNING "patch_typeobject: '${fn}' not found in ${FILE}; left as generated")
  return()
endif()
string(REPLACE "void ${fn}()\n{"
  "static void ${fn}_body();\nvoid ${fn}()\n{\n    static std::once_flag once;\n    std::call_once(once, ${fn}_body);\n}\n\nstatic void ${fn}_body()\n{"
  text "${text}")
set(text "#include <mutex>\n${text}")
file(WRITE "${FILE}" "${text}")
