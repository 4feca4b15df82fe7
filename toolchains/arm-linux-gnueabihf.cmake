# SPDX-License-Identifier: Apache-2.0
# Cross build for 32-bit ARM (hard float) controllers with Debian's
# g++-arm-linux-gnueabihf, tests through qemu-arm.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(TACHY_TRIPLE arm-linux-gnueabihf)
set(TACHY_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
