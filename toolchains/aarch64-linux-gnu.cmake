# SPDX-License-Identifier: Apache-2.0
# Cross build for 64-bit ARM controllers with Debian's g++-aarch64-linux-gnu.
# Tests run through qemu-user (Debian qemu-user); there is no binfmt here, so
# ctest and doctest's test discovery call the emulator explicitly.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(TACHY_TRIPLE aarch64-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
