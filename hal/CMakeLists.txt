# SPDX-License-Identifier: Apache-2.0
# The instrument boundary. Its headers are free of Asio so that firmware/core,
# which consumes the measurement and error types, stays pure; implementations
# (sim_hal, hal/geocom) bring their own I/O.
tachy_library(hal DEPS tachy::fmt)
add_subdirectory(geocom/codec)
