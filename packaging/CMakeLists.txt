# SPDX-License-Identifier: Apache-2.0
# What `cmake --install` and the Debian package (`cpack`, README.md "Installing")
# hold: the four programs, their man pages (help2man, from each program's
# --help), tachyd's systemd unit, configuration file and service user,
# tachyctl's bash completion, and the Python client (host_tools/python).
#
# Paths are relative to the install prefix (the package's is /usr), except the
# configuration file: Debian keeps it in /etc/tachy whatever the prefix, which
# `cmake --install` honours through DESTDIR. The unit names the package's paths
# (/usr/bin/tachyd, /etc/tachy, /var/lib/tachy).

set(tachy_programs tachyd tachyctl tachy-lab tachy-geocom-sim)
install(TARGETS ${tachy_programs} RUNTIME DESTINATION bin)

install(FILES tachyd.service DESTINATION lib/systemd/system)
install(FILES tachy.sysusers DESTINATION lib/sysusers.d RENAME tachy.conf)
install(FILES tachyd.conf DESTINATION /etc/tachy)
install(FILES completions/tachyctl.bash DESTINATION share/bash-completion/completions RENAME tachyctl)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/host_tools/python/tachy DESTINATION lib/python3/dist-packages
        PATTERN __pycache__ EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/PROTOCOL.md ${PROJECT_SOURCE_DIR}/docs/python.md
        DESTINATION share/doc/tachy)

# Man pages from --help. help2man runs each program, so a cross build runs it
# through the build's emulator (qemu-user), by a wrapper of the program's name
# (help2man names the page after the file it runs).
find_program(TACHY_HELP2MAN help2man)
if(TACHY_HELP2MAN)
  set(man_pages)
  set(man_name_tachyd "controller daemon for a robotic total station")
  set(man_name_tachyctl "drive a tachy controller (tachyd) from a terminal")
  set(man_name_tachy-lab "experiments, benchmarks and reports on the simulated instrument")
  set(man_name_tachy-geocom-sim "a Leica GeoCOM device emulator on the simulated instrument")
  set(programs_with_subcommands tachyctl tachy-lab)
  string(JOIN " " emulator ${CMAKE_CROSSCOMPILING_EMULATOR})
  foreach(program ${tachy_programs})
    set(wrapper ${CMAKE_CURRENT_BINARY_DIR}/man-wrappers/${program})
    file(GENERATE OUTPUT ${wrapper}
         CONTENT "#!/bin/sh\nexec ${emulator} $<TARGET_FILE:${program}> \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
    set(page ${CMAKE_CURRENT_BINARY_DIR}/man/${program}.1)
    # Programs with subcommands get a section with each one's --help.
    set(subcommands_page)
    set(subcommands_include)
    if(program IN_LIST programs_with_subcommands)
      set(subcommands ${CMAKE_CURRENT_BINARY_DIR}/man/${program}-subcommands.h2m)
      set(subcommands_page COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/subcommands_h2m.sh ${wrapper} ${program} ${subcommands})
      set(subcommands_include --include=${subcommands})
    endif()
    add_custom_command(
        OUTPUT ${page}.gz
        COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
        ${subcommands_page}
        COMMAND ${TACHY_HELP2MAN} --locale=C.UTF-8 --no-info --version-string=${PROJECT_VERSION}
                "--name=${man_name_${program}}" ${subcommands_include}
                --include=${CMAKE_CURRENT_SOURCE_DIR}/man-see-also.h2m --output=${page} ${wrapper}
        COMMAND gzip -9 -n -f ${page}
        DEPENDS ${program} ${CMAKE_CURRENT_SOURCE_DIR}/man-see-also.h2m ${CMAKE_CURRENT_SOURCE_DIR}/subcommands_h2m.sh
        COMMENT "man page of ${program} (help2man)" VERBATIM)
    list(APPEND man_pages ${page}.gz)
  endforeach()
  add_custom_target(tachy-man-pages ALL DEPENDS ${man_pages})
  install(FILES ${man_pages} DESTINATION share/man/man1)
else()
  message(WARNING "help2man not found: the install and the package have no man pages (host_tools/setup.sh installs it)")
endif()

# The Debian package: tachy_<version>_<arch>.deb.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME tachy)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "tachyd serves a reflectorless robotic total station (Leica GeoCOM or the
 built-in simulator) over JSON-RPC 2.0 on TCP: assisted corner measurement, registration to a CAD
 model, instrument model extraction. With tachyctl (command line), tachy-lab (experiments),
 tachy-geocom-sim (a GeoCOM device emulator) and the Python client module tachy.")
set(CPACK_PACKAGE_CONTACT "tachy maintainers <tachy@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd, python3")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
if(CMAKE_CROSSCOMPILING)
  # dpkg-shlibdeps cannot read the cross sysroot's libraries; a cross build
  # uses fmt header-only, so the C and C++ runtimes are all it links.
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
  endif()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1")
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
endif()
include(CPack)

# The package built, unpacked into a fresh root and run from there. Host only
# (it runs the packaged programs), and not in sanitizer builds, whose programs
# nobody packages.
if(TACHY_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize=")
  add_test(NAME "packaging: the .deb installs into a fresh root and its tachyd answers a ping"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_deb.sh ${PROJECT_BINARY_DIR} ${CMAKE_CPACK_COMMAND}
                   ${PROJECT_VERSION})
  set_tests_properties("packaging: the .deb installs into a fresh root and its tachyd answers a ping"
                       PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "test_deb: passed")
endif()
