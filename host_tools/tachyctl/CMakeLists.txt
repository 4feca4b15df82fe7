# SPDX-License-Identifier: Apache-2.0
# tachyctl: the commands as a library (run in-process by the integration
# tests, tests/integration/tachyctl_test.cpp) and a thin main().
add_library(tachyctl_cli STATIC cli.cpp session.cpp registration_commands.cpp calibrate_command.cpp snapshot_command.cpp
                                faces_command.cpp)
target_include_directories(tachyctl_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tachyctl_cli PUBLIC tachy::protocol_client tachy::protocol CLI11::CLI11 tachy::fmt)
tachy_set_warnings(tachyctl_cli)

add_executable(tachyctl main.cpp)
target_link_libraries(tachyctl PRIVATE tachyctl_cli)
tachy_set_warnings(tachyctl)
