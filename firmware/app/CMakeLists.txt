# SPDX-License-Identifier: Apache-2.0
# The shell: io_context, HAL wiring, TCP and HTTP servers, journal files, main().
tachy_library(app UNITY DEPS tachy::core tachy::mesh_io tachy::sim_hal tachy::geocom tachy::protocol tachy::fmt
              Boost::headers CLI11::CLI11 nlohmann_json::nlohmann_json)

# The page tachyd serves on --http, embedded at build time.
file(GLOB_RECURSE tachy_web_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/web/*)
set(tachy_web_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(
  OUTPUT ${tachy_web_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${PROJECT_SOURCE_DIR}/firmware/web -DOUTPUT=${tachy_web_assets_cpp}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedWebAssets.cmake
  DEPENDS ${tachy_web_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedWebAssets.cmake
  COMMENT "Embedding firmware/web"
  VERBATIM)
target_sources(tachy_app PRIVATE ${tachy_web_assets_cpp})
set_source_files_properties(${tachy_web_assets_cpp} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_executable(tachyd tachyd_main.cpp)
target_link_libraries(tachyd PRIVATE tachy::app)
tachy_set_warnings(tachyd)
if(TACHY_STATIC_TACHYD)
  # One self-contained binary for the controller: no shared libraries to ship.
  target_link_options(tachyd PRIVATE -static)
endif()
target_compile_definitions(tachy_app PUBLIC TACHY_VERSION="${PROJECT_VERSION}")
