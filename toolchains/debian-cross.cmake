# SPDX-License-Identifier: Apache-2.0
# Shared part of the Debian cross toolchains. Expects TACHY_TRIPLE (and
# optionally TACHY_QEMU, default qemu-<processor>).
set(CMAKE_C_COMPILER ${TACHY_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${TACHY_TRIPLE}-g++)

if(NOT TACHY_QEMU)
  set(TACHY_QEMU qemu-${CMAKE_SYSTEM_PROCESSOR})
endif()
find_program(TACHY_QEMU_PROGRAM ${TACHY_QEMU} REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${TACHY_QEMU_PROGRAM} -L /usr/${TACHY_TRIPLE})

# Libraries and programs come from the target's sysroot only. Packages may
# also come from the build machine: every dependency except fmt is
# header-only and architecture-independent, and fmt is used header-only.
set(CMAKE_FIND_ROOT_PATH /usr/${TACHY_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
