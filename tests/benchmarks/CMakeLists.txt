# SPDX-License-Identifier: Apache-2.0
# Google Benchmark programs (Debian libbenchmark-dev), outside ctest's
# pass/fail: each reports its figures against a baseline measured in the same
# run. Build with -DTACHY_BUILD_BENCHMARKS=ON (the `bench` preset).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(stem ${source} NAME_WE)
  add_executable(${stem} ${source})
  target_link_libraries(${stem} PRIVATE benchmark::benchmark tachy::core tachy::sim_hal)
  tachy_set_warnings(${stem})
endforeach()
