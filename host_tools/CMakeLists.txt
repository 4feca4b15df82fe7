# SPDX-License-Identifier: Apache-2.0
# Programs for the host beside the instrument.

add_executable(tachyctl tachyctl/main.cpp)
target_link_libraries(tachyctl PRIVATE tachy::protocol_client CLI11::CLI11 tachy::fmt)
tachy_set_warnings(tachyctl)

add_executable(tachy-lab tachy_lab/main.cpp)
target_link_libraries(tachy-lab PRIVATE tachy::core tachy::sim_hal CLI11::CLI11 tachy::fmt)
tachy_set_warnings(tachy-lab)

add_executable(tachy-geocom-sim tachy_geocom_sim/main.cpp)
target_link_libraries(tachy-geocom-sim PRIVATE tachy::sim_hal CLI11::CLI11 tachy::fmt)
tachy_set_warnings(tachy-geocom-sim)
