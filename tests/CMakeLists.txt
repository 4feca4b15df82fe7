# SPDX-License-Identifier: Apache-2.0
# One executable per test file; every doctest case becomes one ctest test.
# Unit tests mirror the source tree: tests/unit/<source folder>/<file>_test.cpp
# (e.g. tests/unit/firmware/core/tsp_test.cpp) links the library built from
# <source folder>; its ctest names start with "<source folder>/<file>_test: ".
include(doctest)

add_library(tachy_test_main OBJECT support/doctest_main.cpp)
target_link_libraries(tachy_test_main PUBLIC doctest::doctest)

# Source folder -> the libraries its unit tests link.
set(tachy_unit_firmware/geometry tachy::geometry)
set(tachy_unit_firmware/mesh_io tachy::mesh_io)
set(tachy_unit_firmware/core tachy::core)
set(tachy_unit_firmware/app tachy::app)
set(tachy_unit_hal tachy::hal)
set(tachy_unit_hal/geocom tachy::geocom tachy::sim_hal)
set(tachy_unit_hal/geocom/codec tachy::geocom_codec)
set(tachy_unit_protocol tachy::protocol)
set(tachy_unit_sim_hal tachy::sim_hal)
set(tachy_unit_host_tools/tachy_lab/sim_uncertainty tachy::sim_uncertainty)
set(tachy_integration tachy::app tachy::protocol_client)

# The test's name is its path below tests/ (below tests/unit/ for unit tests),
# e.g. firmware/core/tsp_test; the target is that path with '_' for '/'.
function(tachy_add_test source)
  get_filename_component(stem ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  file(RELATIVE_PATH folder ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
  string(REGEX REPLACE "^unit/" "" folder ${folder})
  string(REPLACE "/" "_" target_folder ${folder})
  set(target ${target_folder}_${stem})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE tachy_test_main ${ARGN})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${target} PRIVATE
      TACHY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  tachy_set_warnings(${target})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # Tests that run threads carry the label "threads": the tsan preset builds
  # (target tachy_thread_tests) and runs only those.
  set(properties TIMEOUT 300)
  if(folder MATCHES "^(integration|system)$" OR "${folder}/${stem}" IN_LIST tachy_thread_unit_tests)
    list(APPEND properties LABELS threads)
    add_dependencies(tachy_thread_tests ${target})
  endif()
  doctest_discover_tests(${target} TEST_PREFIX "${folder}/${stem}: " PROPERTIES ${properties})
endfunction()

# Unit tests that run threads: the simulator's capture renders on its own
# thread and posts the image back to the io_context.
set(tachy_thread_unit_tests sim_hal/sim_instrument_test)
add_custom_target(tachy_thread_tests)

file(GLOB_RECURSE unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(source ${unit_sources})
  get_filename_component(dir ${source} DIRECTORY)
  file(RELATIVE_PATH folder ${CMAKE_CURRENT_SOURCE_DIR}/unit ${dir})
  if(NOT DEFINED tachy_unit_${folder})
    message(FATAL_ERROR "tests/unit/${folder}: no library is mapped to this folder in tests/CMakeLists.txt")
  endif()
  tachy_add_test(${source} ${tachy_unit_${folder}})
endforeach()

# White-box tests of internal headers.
target_include_directories(firmware_geometry_bvh_slab_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/geometry/src)
target_include_directories(protocol_json_text_test PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)

file(GLOB integration_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*_test.cpp)
foreach(source ${integration_sources})
  tachy_add_test(${source} ${tachy_integration})
endforeach()
# Tests that start a program as a child process need it built first.
if(TARGET sim_hal_geocom_sim_cli_test)
  add_dependencies(sim_hal_geocom_sim_cli_test tachy-geocom-sim)
endif()
# tachyctl's commands run in-process against the fixture daemon.
if(TARGET integration_tachyctl_test)
  target_link_libraries(integration_tachyctl_test PRIVATE tachyctl_cli)
endif()


# System tests run the real binaries as child processes, so they are built for
# the host only (a cross build's test would have to exec a foreign binary).
if(NOT CMAKE_CROSSCOMPILING)
  file(GLOB system_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/system/*_test.cpp)
  foreach(source ${system_sources})
    tachy_add_test(${source} tachy::app tachy::protocol_client tachy::child_process)
    get_filename_component(stem ${source} NAME_WE)
    target_compile_definitions(system_${stem} PRIVATE TACHY_TACHYD_PATH="$<TARGET_FILE:tachyd>"
                                                      TACHY_GEOCOM_SIM_PATH="$<TARGET_FILE:tachy-geocom-sim>")
    add_dependencies(system_${stem} tachyd tachy-geocom-sim)
  endforeach()
  foreach(lab_test system_tachy_lab_bench_test system_tachy_lab_merge_test system_tachy_lab_support_mcs_test)
    target_compile_definitions(${lab_test} PRIVATE TACHY_LAB_PATH="$<TARGET_FILE:tachy-lab>")
    add_dependencies(${lab_test} tachy-lab)
  endforeach()
  # Under ASan the allocator's quarantine makes RSS count freed memory, under
  # TSan the shadow memory of every page touched (216 MB for 64 scans): the
  # retained-results test then reports the growth without bounding it.
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=[a-z,]*(address|thread)")
    target_compile_definitions(system_retained_results_test PRIVATE TACHY_RSS_NOT_A_BOUND=1)
  endif()
endif()

# tachyd without --journal, started from the checkout as run_demo.sh --serve
# does: the journal lands in the state directory, not in the checkout.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME "system/journal_location: the default journal is outside the checkout"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system/journal_location.sh $<TARGET_FILE:tachyd> ${PROJECT_SOURCE_DIR})
  set_tests_properties("system/journal_location: the default journal is outside the checkout" PROPERTIES
      PASS_REGULAR_EXPRESSION "journal_location: passed" TIMEOUT 60 LABELS threads)
  add_dependencies(tachy_thread_tests tachyd)
endif()

# Smoke tests of tachy-lab's simulation-uncertainty subcommands:
# a few samples, the output checked for the keys their JSON promises.
add_test(NAME "host_tools/tachy_lab: sim-uncertainty json"
         COMMAND tachy-lab sim-uncertainty --samples 3 --json)
set_tests_properties("host_tools/tachy_lab: sim-uncertainty json" PROPERTIES
    PASS_REGULAR_EXPRESSION "\"extended_analytic_u_m\".*\"table_4_7\".*\"extended_analytic_u_m\".*\"mcs_u_m\"" TIMEOUT 120)
add_test(NAME "host_tools/tachy_lab: sim-uncertainty plot"
         COMMAND tachy-lab sim-uncertainty --samples 2 --plot ${CMAKE_CURRENT_BINARY_DIR}/sim_uncertainty_smoke.svg)
set_tests_properties("host_tools/tachy_lab: sim-uncertainty plot" PROPERTIES
    PASS_REGULAR_EXPRESSION "plot written to .*sim_uncertainty_smoke.svg" TIMEOUT 120)
add_test(NAME "host_tools/tachy_lab: budget json"
         COMMAND tachy-lab budget --profile thesis-mcs --distance 10 --alpha 1.0472 --json)
set_tests_properties("host_tools/tachy_lab: budget json" PROPERTIES
    PASS_REGULAR_EXPRESSION "\"expanded_uncertainty_m\"" TIMEOUT 60)
add_test(NAME "host_tools/tachy_lab: budget rejects a distance out of range"
         COMMAND tachy-lab budget --profile ms60-like --distance 5000 --alpha 0)
set_tests_properties("host_tools/tachy_lab: budget rejects a distance out of range" PROPERTIES
    PASS_REGULAR_EXPRESSION "distance 5000 m is outside the EDM range" TIMEOUT 60)

# A short run of tachy-lab load against a tachyd it starts:
# every request answered, RSS growth bounded. A full run (64 × 1000) is in
# docs/results.md ("Load"). Host only: the tool starts tachyd as a child process.
if(NOT CMAKE_CROSSCOMPILING)
  # The RSS growth bound holds in release builds; under ASan the allocator's
  # quarantine makes RSS count freed memory, so there it is not a bound on tachyd.
  set(tachy_load_rss_limit "")
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=[a-z,]*address")
    set(tachy_load_rss_limit --max-rss-growth-kb 4194304)
  endif()
  add_test(NAME "host_tools/tachy_lab: load smoke"
           COMMAND tachy-lab load --tachyd $<TARGET_FILE:tachyd> --clients 16 --requests 60 --scan-points 4
                   ${tachy_load_rss_limit})
  set_tests_properties("host_tools/tachy_lab: load smoke" PROPERTIES
      PASS_REGULAR_EXPRESSION "load: passed" FAIL_REGULAR_EXPRESSION "load: FAILED" TIMEOUT 120)
  # instrument.angles answers busy while the scan runs: the run must fail on those answers.
  add_test(NAME "host_tools/tachy_lab: load fails on error answers"
           COMMAND tachy-lab load --tachyd $<TARGET_FILE:tachyd> --clients 4 --requests 40 --scan-points 4
                   --calls angles ${tachy_load_rss_limit})
  set_tests_properties("host_tools/tachy_lab: load fails on error answers" PROPERTIES
      PASS_REGULAR_EXPRESSION "load: FAILED" FAIL_REGULAR_EXPRESSION "load: passed" TIMEOUT 120)
endif()

# The GeoCOM link-fault soak, short: a few hundred operations
# of tachyd --hal geocom against tachy-geocom-sim with intermittent faults
# (lost replies left out: each costs a whole positioning timeout). The full
# soak is `tachy-lab link-soak` (docs/geocom.md).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME "host_tools/tachy_lab: link-soak short"
           COMMAND tachy-lab link-soak --ops 300 --lose-rate 0 --delay-rate 0.004 --sleep-rate 0.02
                   --disconnect-rate 0.005 --drop-rate 2e-4 --corrupt-rate 2e-4
                   --tachyd $<TARGET_FILE:tachyd> --geocom-sim $<TARGET_FILE:tachy-geocom-sim>)
  set_tests_properties("host_tools/tachy_lab: link-soak short" PROPERTIES
      PASS_REGULAR_EXPRESSION "link soak: PASS" TIMEOUT 120)
endif()

# The Python client (host_tools/python) against the real tachyd on the
# simulator: its tests, docs/python.md's session script as written, and every
# request/answer example of PROTOCOL.md (test_protocol_examples.py), every
# message of which is checked against docs/protocol.schema.json
# (test_protocol_schema.py checks the document itself), and every job kind's
# job.result against its own shape (test_job_results.py).
# Host only: the tests start tachyd as a child process.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter)
  foreach(module test_client test_example test_job_results test_protocol_examples test_protocol_schema)
    add_test(NAME "host_tools/python: ${module}"
             COMMAND Python3::Interpreter -m unittest -v ${module}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/host_tools/python/tests)
    set_tests_properties("host_tools/python: ${module}" PROPERTIES TIMEOUT 300
        ENVIRONMENT "TACHY_TACHYD=$<TARGET_FILE:tachyd>;TACHY_LAB=$<TARGET_FILE:tachy-lab>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
  # The package is typed: its annotations are checked, for the oldest Python
  # it supports. Without mypy the test fails and says where it comes from.
  find_program(TACHY_MYPY mypy)
  if(TACHY_MYPY)
    set(mypy_command ${TACHY_MYPY} --strict --python-version 3.9 --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/mypy_cache
                     tachy tests)
  else()
    set(mypy_command sh -c "echo 'mypy not found: host_tools/setup.sh installs mypy'; exit 1")
  endif()
  add_test(NAME "host_tools/python: mypy --strict" COMMAND ${mypy_command}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/host_tools/python)
  set_tests_properties("host_tools/python: mypy --strict" PROPERTIES TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "^Success: no issues found")
endif()
