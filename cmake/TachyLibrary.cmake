# SPDX-License-Identifier: Apache-2.0
# tachy_library(<name> [UNITY] DEPS <targets...>)
#
# One static library per folder of the layout. Public headers live in
# <folder>/include/tachy/<name>/ and sources in <folder>/src/, so a target can
# only include the headers of the targets it links: the dependency rule of
# docs/DESIGN.md §2 is enforced by the link graph.
function(tachy_library name)
  cmake_parse_arguments(ARG "UNITY" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(tachy_${name} STATIC ${sources})
  add_library(tachy::${name} ALIAS tachy_${name})
  target_include_directories(tachy_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(tachy_${name} PUBLIC ${ARG_DEPS})
  tachy_set_warnings(tachy_${name})
  # UNITY libraries compile as one translation unit when TACHY_UNITY_BUILD is
  # on: their heavy headers (Asio's coroutine machinery above all) are then
  # parsed once instead of once per source file. Such a library's files must
  # not define the same internal names.
  if(ARG_UNITY AND TACHY_UNITY_BUILD)
    set_target_properties(tachy_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
endfunction()
