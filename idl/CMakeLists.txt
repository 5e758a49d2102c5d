# idl/*.idl -> C++ by fastddsgen at build time, with type objects so generic
# DDS tools (and content filters) can discover the types. Nothing generated
# is committed. Files are listed explicitly, never globbed. One generator
# behaviour is patched after generation (patch_typeobject.cmake says why).
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(ROUNDUP_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/roundup.idl)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)

function(roundup_idl_outputs out_var idl)
  get_filename_component(stem ${idl} NAME_WE)
  set(${out_var}
      ${gen_dir}/${stem}.cxx ${gen_dir}/${stem}.h
      ${gen_dir}/${stem}PubSubTypes.cxx ${gen_dir}/${stem}PubSubTypes.h
      ${gen_dir}/${stem}TypeObject.cxx ${gen_dir}/${stem}TypeObject.h
      PARENT_SCOPE)
endfunction()

set(generated "")
foreach(idl ${ROUNDUP_IDL_FILES})
  roundup_idl_outputs(outs ${idl})
  get_filename_component(stem ${idl} NAME_WE)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
    COMMAND ${FASTDDSGEN} -typeobject -replace -cs -d ${gen_dir} ${idl}
    COMMAND ${CMAKE_COMMAND} -DFILE=${gen_dir}/${stem}TypeObject.cxx -DSTEM=${stem}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/patch_typeobject.cmake
    DEPENDS ${idl} ${CMAKE_CURRENT_SOURCE_DIR}/patch_typeobject.cmake
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  list(APPEND generated ${outs})
endforeach()

add_library(roundup_idl STATIC ${generated})
target_include_directories(roundup_idl PUBLIC ${gen_dir})
target_link_libraries(roundup_idl PUBLIC fastrtps fastcdr)
