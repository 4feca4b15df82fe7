# SPDX-License-Identifier: Apache-2.0
# Warnings are applied per target, never globally, so third-party headers pulled
# in as SYSTEM includes stay quiet.
function(tachy_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wold-style-cast)
  if(TACHY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # armhf g++ notes ABI changes of std::pair/variant parameter passing made in
  # GCC 7.1; they concern mixing objects built by old compilers, which we never do.
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    target_compile_options(${target} PRIVATE -Wno-psabi)
  endif()
endfunction()
