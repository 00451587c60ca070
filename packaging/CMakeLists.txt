# Install layout and the Debian package (CPack DEB). See docs/PACKAGING.md.
#
#   bin/s2c                                  the one executable
#   share/s2c/assets/                        MJCF models, LCM types, IDL (found by backend/base/paths.cpp)
#   share/doc/s2c/                           docs/*.md, README.md
#   share/applications/s2c-ui.desktop        the operator UI (s2c ui)
#   share/s2c/packaging/s2c-console.service  systemd unit example for the console (not enabled)
#
# The binary looks for its assets in CMAKE_INSTALL_PREFIX/share/s2c/assets
# (compiled in through S2C_INSTALL_DATADIR) and then in /usr/share/s2c/assets,
# so a package for /usr should be configured with -DCMAKE_INSTALL_PREFIX=/usr
# (`make deb` does, in its own build folder, with -DS2C_NATIVE=OFF).
include(GNUInstallDirs)

install(TARGETS s2c RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${S2C_INSTALL_DATADIR}/assets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)
install(FILES s2c-ui.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES s2c-console.service DESTINATION ${S2C_INSTALL_DATADIR}/packaging)

# --- CPack: one .deb ---------------------------------------------------------
set(S2C_PACKAGE_MAINTAINER "s2c maintainers <maintainers@s2c.invalid>"
    CACHE STRING "Maintainer field of the Debian package")

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "s2c")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "s2c")
set(CPACK_PACKAGE_CONTACT "${S2C_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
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

set(CPACK_DEBIAN_PACKAGE_NAME "s2c")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # s2c_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${S2C_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
# The long description (CPack puts CPACK_PACKAGE_DESCRIPTION_SUMMARY above it).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "s2c trains and runs Safety to Competence (S2C) robot policies for competitive
two-robot touchdown games in MuJoCo: stage-1 robust safety filter synthesis,
stage-2 filtered multi-agent RL, safe-RL baselines, round-robin tournaments
with Elo ratings, and a live console with an operator UI for rounds against a
human on a Unitree Go2 or in a simulated twin. One executable, s2c, with a
subcommand per job; models and message definitions in /usr/share/s2c/assets.")
# Run-time libraries from the binary's NEEDED entries (dpkg-shlibdeps):
# MuJoCo, OpenCV (core, imgproc, imgcodecs, videoio and through it FFmpeg's
# codecs), LCM, yaml-cpp, SQLite, OpenSSL, assimp, GLFW, EGL/OpenGL,
# tinyxml2, Cyclone DDS, stb, Google Benchmark.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Not linked but needed at run time: Mesa's EGL for the headless (surfaceless)
# renderer of `s2c ui --headless` / `s2c render`, and its GL drivers.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libegl-mesa0, libgl1-mesa-dri")
# gnuplot draws the report figures (report.figures: false works without it).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox")
# lcm-logplayer and friends for the per-round LCM logs; DDS tools for the Go2
# network; a virtual display for the windowed UI on a headless machine.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "liblcm-bin, cyclonedds-tools, xvfb")

include(CPack)
