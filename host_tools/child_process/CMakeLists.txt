# SPDX-License-Identifier: Apache-2.0
# Starting the real programs as child processes (system tests, tachy-lab
# soaks): a child with its output in a log, and the GeoCOM rig (the emulator
# with tachyd on it), the journal's crash-and-damage soak.
add_library(tachy_child_process STATIC src/child_process.cpp src/geocom_rig.cpp src/journal_soak.cpp)
add_library(tachy::child_process ALIAS tachy_child_process)
target_include_directories(tachy_child_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tachy_child_process PUBLIC tachy::protocol_client tachy::core tachy::fmt)
tachy_set_warnings(tachy_child_process)
