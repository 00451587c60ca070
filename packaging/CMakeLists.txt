# Install layout and the Debian packages (CPack DEB). See docs/PACKAGING.md.
#
# Component `runtime` (package s2c; every install() rule without a COMPONENT
# in this folder):
#   bin/s2c                                  the one executable
#   share/s2c/assets/                        MJCF models, LCM types, IDL (found by backend/base/paths.cpp)
#   share/doc/s2c/                           docs/*.md, README.md, copyright, changelog.gz
#   share/applications/s2c-ui.desktop        the operator UI (s2c ui)
#   share/s2c/packaging/s2c-console.service  systemd unit example for the console (not enabled)
#   /etc/s2c/console.yaml                    the console's configuration (a conffile; the unit
#                                            reads it); PREFIX/etc/s2c for a prefix other than /usr
#   share/lintian/overrides/s2c              lintian tags the package carries on purpose
# Component `dev` (package s2c-dev): headers, static libraries, the CMake
# package and s2c.pc (cmake/install-library.cmake), share/doc/s2c-dev/.
#
# The binary looks for its assets in CMAKE_INSTALL_PREFIX/share/s2c/assets
# (compiled in through S2C_INSTALL_DATADIR) and then in /usr/share/s2c/assets,
# so a package for /usr should be configured with -DCMAKE_INSTALL_PREFIX=/usr
# (`make deb` does, in its own build folder, with -DS2C_NATIVE=OFF).
include(GNUInstallDirs)
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

install(TARGETS s2c RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${S2C_INSTALL_DATADIR}/assets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)
install(FILES s2c-ui.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES s2c-console.service DESTINATION ${S2C_INSTALL_DATADIR}/packaging)
add_subdirectory(man)  # share/man/man1: a page per command (help2man); then completion/: bash completion
add_subdirectory(completion)
add_subdirectory(lcm-spy)  # s2c_lcmtypes.jar + lcm-spy wrapper, built only when javac and liblcm-java are present

# --- copyright, changelog (Debian policy 12.5, 12.7) -------------------------
# LICENSE is the Apache-2.0 text; `copyright` (machine-readable, DEP-5) says
# what it covers and points at /usr/share/common-licenses/Apache-2.0.
# The changelog's newest entry must be this version (a release bumps both).
file(STRINGS changelog S2C_CHANGELOG_TOP LIMIT_COUNT 1)
if(NOT S2C_CHANGELOG_TOP MATCHES "^s2c \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "packaging/changelog: the newest entry is '${S2C_CHANGELOG_TOP}'; "
                      "expected 's2c (${PROJECT_VERSION}) ...' (project(s2c VERSION ${PROJECT_VERSION}))")
endif()
# gzip -9n: no name or time stamp in the file, so the package is reproducible.
configure_file(changelog ${CMAKE_CURRENT_BINARY_DIR}/changelog COPYONLY)
find_program(S2C_GZIP gzip REQUIRED)
execute_process(COMMAND ${S2C_GZIP} -9nkf ${CMAKE_CURRENT_BINARY_DIR}/changelog RESULT_VARIABLE gz_rc)
if(NOT gz_rc EQUAL 0)
  message(FATAL_ERROR "packaging: gzip -9n of the changelog failed (${gz_rc})")
endif()
foreach(comp runtime dev)
  set(docdir ${CMAKE_INSTALL_DOCDIR})
  if(comp STREQUAL "dev")
    set(docdir ${CMAKE_INSTALL_DATAROOTDIR}/doc/s2c-dev)
  endif()
  install(FILES copyright ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz DESTINATION ${docdir} COMPONENT ${comp})
endforeach()
install(FILES lintian-overrides DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/lintian/overrides RENAME s2c)

# --- /etc/s2c/console.yaml ---------------------------------------------------
# Where packaging/s2c-console.service reads it. The system configuration
# folder follows GNUInstallDirs' rule, decided at install time so that
# `cmake --install --prefix P` honours P: /etc for the prefix /usr (the
# package), PREFIX/etc otherwise. An existing file is kept (it is the
# operator's) unless DESTDIR stages a package (CPack); dpkg handles the
# package's copy as a conffile.
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(s2c_etc \"/etc/s2c\")
  else()
    set(s2c_etc \"\${CMAKE_INSTALL_PREFIX}/etc/s2c\")
  endif()
  if(\"\$ENV{DESTDIR}\" STREQUAL \"\" AND EXISTS \"\${s2c_etc}/console.yaml\")
    message(STATUS \"Keeping: \${s2c_etc}/console.yaml (the installed configuration)\")
  else()
    file(INSTALL DESTINATION \"\${s2c_etc}\" TYPE FILE FILES \"${CMAKE_CURRENT_SOURCE_DIR}/console.yaml\")
  endif()")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/conffiles "/etc/s2c/console.yaml\n")

# --- the library (component dev) --------------------------------------------
include(${PROJECT_SOURCE_DIR}/cmake/install-library.cmake)

# --- CPack: two .debs, s2c (runtime) and s2c-dev (dev) -----------------------
set(S2C_PACKAGE_MAINTAINER "s2c maintainers <maintainers@s2c.invalid>"
    CACHE STRING "Maintainer field of the Debian package")

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "s2c")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "s2c")
set(CPACK_PACKAGE_CONTACT "${S2C_PACKAGE_MAINTAINER}")
# Each package's synopsis is the first line of its component description
# below: CPackDeb prepends CPACK_PACKAGE_DESCRIPTION_SUMMARY to every package
# unless it is CPack's default, so it is left at that default.
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_NAME} built using CMake")
set(CPACK_PACKAGE_INSTALL_DIRECTORY "s2c")
set(CPACK_PACKAGE_CHECKSUM SHA256)
set(CPACK_STRIP_FILES ON)  # the packaged binary without its symbol table
# A Debian package installs under /usr. The compiled-in asset path follows
# CMAKE_INSTALL_PREFIX; paths.cpp also tries /usr/share/s2c/assets, so a
# package from a build with another prefix still finds its assets.
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "packaging: CMAKE_INSTALL_PREFIX is ${CMAKE_INSTALL_PREFIX}; the .deb installs under /usr "
                 "(configure with -DCMAKE_INSTALL_PREFIX=/usr for a package, as `make deb` does)")
endif()

# One package per install component. Every component is packaged: an
# install() rule left without a COMPONENT outside this folder would show up
# as an extra s2c-unspecified package (tests/packaging checks there are two).
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_GROUPING IGNORE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # s2c_VERSION_ARCH.deb, s2c-dev_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${S2C_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")

# s2c: the executable, its assets, docs and the console's configuration.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME "s2c")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION "science")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "${PROJECT_DESCRIPTION}
s2c trains and runs Safety to Competence (S2C) robot policies for competitive
two-robot touchdown games in MuJoCo: stage-1 robust safety filter synthesis,
stage-2 filtered multi-agent RL, safe-RL baselines, round-robin tournaments
with Elo ratings, and a live console with an operator UI for rounds against a
human on a Unitree Go2 or in a simulated twin. One executable, s2c, with a
subcommand per job; models and message definitions in /usr/share/s2c/assets.")
# Run-time libraries from the binary's NEEDED entries (dpkg-shlibdeps):
# MuJoCo, OpenCV (core, imgproc, imgcodecs, videoio and through it FFmpeg's
# codecs), LCM, yaml-cpp, SQLite, OpenSSL, assimp, GLFW, EGL/OpenGL,
# tinyxml2, Cyclone DDS, stb, Google Benchmark.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# Not linked but needed at run time: Mesa's EGL for the headless (surfaceless)
# renderer of `s2c ui --headless` / `s2c render`, and its GL drivers.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "libegl-mesa0, libgl1-mesa-dri")
# gnuplot draws the report figures (report.figures: false works without it).
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "gnuplot-nox")
# lcm-logplayer and friends for the per-round LCM logs; DDS tools for the Go2
# network; a virtual display for the windowed UI on a headless machine.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "liblcm-bin, cyclonedds-tools, xvfb")
# /etc/s2c/console.yaml is a conffile: an upgrade keeps the operator's edits.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/conffiles)

# s2c-dev: headers, static libraries, find_package(s2c) and s2c.pc. The
# libraries are static (no run-time package needed); their users compile
# against the headers of Eigen, LCM, yaml-cpp and OpenSSL, and the CMake
# package finds LCM through pkg-config.
set(CPACK_DEBIAN_DEV_PACKAGE_NAME "s2c-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION "libdevel")
set(CPACK_COMPONENT_DEV_DESCRIPTION
    "Safety to Competence: development files for embedding the safety filter
Headers, static libraries, a CMake package (find_package(s2c): s2c::filter,
s2c::nn, s2c::comm, s2c::policy, s2c::game, s2c::base) and a pkg-config file
(s2c.pc) for embedding the deployed S2C safety filter, the task policies and
the LCM message types of s2c in another controller. Headers under
/usr/include/s2c, included as \"backend/filter/learned.h\".")
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), liblcm-dev, libyaml-cpp-dev, libssl-dev, pkg-config")
set(CPACK_DEBIAN_DEV_PACKAGE_SUGGESTS "s2c")

include(CPack)
