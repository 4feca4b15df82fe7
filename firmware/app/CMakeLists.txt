# SPDX-License-Identifier: Apache-2.0
# The shell: io_context, HAL wiring, TCP server, journal files, main().
tachy_library(app UNITY DEPS tachy::core tachy::mesh_io tachy::sim_hal tachy::geocom tachy::protocol tachy::fmt
              Boost::headers CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(tachyd tachyd_main.cpp)
target_link_libraries(tachyd PRIVATE tachy::app)
tachy_set_warnings(tachyd)
if(TACHY_STATIC_TACHYD)
  # One self-contained binary for the controller: no shared libraries to ship.
  target_link_options(tachyd PRIVATE -static)
endif()
target_compile_definitions(tachy_app PUBLIC TACHY_VERSION="${PROJECT_VERSION}")
