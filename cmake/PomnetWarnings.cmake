# Warnings for every pomnet target; -Werror with POMNET_WERROR (CI).
add_library(pomnet_warnings INTERFACE)
target_compile_options(pomnet_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual -Wnull-dereference)
if(POMNET_WERROR)
  target_compile_options(pomnet_warnings INTERFACE -Werror)
endif()
if(POMNET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# pomnet_library(NAME name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# A library with its headers in include/, alias pomnet::name.
function(pomnet_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(pomnet_${ARG_NAME} ${ARG_SOURCES})
  add_library(pomnet::${ARG_NAME} ALIAS pomnet_${ARG_NAME})
  target_include_directories(pomnet_${ARG_NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(pomnet_${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS}
    PRIVATE ${ARG_PRIVATE_DEPS} pomnet_warnings)
endfunction()
