# SPDX-License-Identifier: Apache-2.0
# tachy_library(<name> DEPS <targets...>)
#
# One static library per folder of the layout. Public headers live in
# <folder>/include/tachy/<name>/ and sources in <folder>/src/, so a target can
# only include the headers of the targets it links: the dependency rule of
# DESIGN.md §2 is enforced by the link graph.
function(tachy_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(tachy_${name} STATIC ${sources})
  add_library(tachy::${name} ALIAS tachy_${name})
  target_include_directories(tachy_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(tachy_${name} PUBLIC ${ARG_DEPS})
  tachy_set_warnings(tachy_${name})
endfunction()
