# SPDX-License-Identifier: Apache-2.0
# Pure math: no I/O, no clocks, no Asio.
tachy_library(geometry DEPS Eigen3::Eigen tachy::fmt)
