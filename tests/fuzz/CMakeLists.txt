# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets. They need clang: configure with the `fuzz` preset, which
# instruments everything with -fsanitize=fuzzer-no-link,address,undefined.
# host_tools/fuzz.sh runs them on their corpora in tests/fuzz/corpus/<name>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TACHY_FUZZ needs clang (libFuzzer); use the fuzz preset")
endif()

function(tachy_fuzz_target name)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  tachy_set_warnings(fuzz_${name})
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

tachy_fuzz_target(protocol_codec tachy::protocol)
tachy_fuzz_target(mesh tachy::mesh_io)
tachy_fuzz_target(profile tachy::sim_hal)
tachy_fuzz_target(geocom_reply tachy::geocom_codec)
# The daemon's own targets link tachy::app (Asio coroutines): opt in, they
# take a long clang build.
option(TACHY_FUZZ_APP "Also build the fuzz targets that link tachy::app (config file, whole session)" OFF)
if(TACHY_FUZZ_APP)
  # clang 14 cannot emit -fsanitize=function's prologue data for coroutine
  # parts placed in other sections ("Cannot represent a difference across
  # sections", llvm-project issue 49689); the rest of UBSan stays on.
  foreach(coroutine_library tachy_app tachy_geocom)
    target_compile_options(${coroutine_library} PRIVATE -fno-sanitize=function)
  endforeach()
  tachy_fuzz_target(daemon_options tachy::app)
  tachy_fuzz_target(daemon_session tachy::app)
endif()
