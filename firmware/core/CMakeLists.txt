# SPDX-License-Identifier: Apache-2.0
# Pure controller logic: no I/O, no sockets, no clocks, no Asio.
# Boost.Math (header-only) for the χ² quantiles of the integrity tests.
tachy_library(core DEPS tachy::geometry tachy::hal nlohmann_json::nlohmann_json Boost::headers)
