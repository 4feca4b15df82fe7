# SPDX-License-Identifier: Apache-2.0
# The GeoCOM ASCII codec: request/reply lines, value tokens, CRC-16, return
# codes and RPC numbers. Pure: no Asio, no sockets, no clocks. Both the driver
# (hal/geocom) and the emulator (sim_hal) use it.
tachy_library(geocom_codec DEPS tachy::hal tachy::fmt)
