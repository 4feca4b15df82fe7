# SPDX-License-Identifier: Apache-2.0
# Warnings are applied per target, never globally, so third-party headers pulled
# in as SYSTEM includes stay quiet.
function(tachy_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wold-style-cast)
  if(TACHY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # g++ 12 reports -Wmaybe-uninitialized inside std::variant and std::optional
  # moves at -O2 where no path reads uninitialised storage (a false positive
  # fixed in later releases); it cannot be silenced at the call site, so it is
  # off for g++ < 13.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  # armhf g++ notes ABI changes of std::pair/variant parameter passing made in
  # GCC 7.1; they concern mixing objects built by old compilers, which we never do.
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    target_compile_options(${target} PRIVATE -Wno-psabi)
  endif()
endfunction()
