# pomnet_idl_generate(TARGET name FILES a.idl ...)
# Runs fastddsgen on each IDL file into the build tree (generated code is never
# committed) and wraps the result in a static library that others link.
find_program(FASTDDSGEN fastddsgen REQUIRED)

function(pomnet_idl_generate)
  cmake_parse_arguments(ARG "" "TARGET" "FILES" ${ARGN})
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
  set(sources)
  foreach(idl IN LISTS ARG_FILES)
    get_filename_component(abs "${idl}" ABSOLUTE)
    get_filename_component(stem "${idl}" NAME_WE)
    set(gen "${out_dir}/${stem}.cxx" "${out_dir}/${stem}.h"
            "${out_dir}/${stem}PubSubTypes.cxx" "${out_dir}/${stem}PubSubTypes.h")
    add_custom_command(
      OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -E make_directory "${out_dir}"
      COMMAND ${FASTDDSGEN} -replace -cs -d "${out_dir}" "${abs}"
      DEPENDS "${abs}"
      COMMENT "fastddsgen ${stem}.idl"
      VERBATIM)
    list(APPEND sources ${gen})
  endforeach()
  add_library(${ARG_TARGET} STATIC ${sources})
  target_include_directories(${ARG_TARGET} PUBLIC "${out_dir}")
  target_link_libraries(${ARG_TARGET} PUBLIC fastrtps fastcdr)
  # Generated code is not ours to keep warning-clean.
  target_compile_options(${ARG_TARGET} PRIVATE -w)
  set_target_properties(${ARG_TARGET} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
