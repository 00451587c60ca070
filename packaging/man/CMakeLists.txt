# Man pages, made at build time from each command's --help by help2man
# (packaging/man/generate.sh), installed to share/man/man1: s2c.1 and one
# s2c-COMMAND.1 per command (s2c-config-show.1 for `s2c config show`).
# tests/docs/test_manuals.cpp checks one page per command, each naming its flags.
find_program(HELP2MAN help2man)
if(NOT HELP2MAN)
  message(FATAL_ERROR "help2man not found: scripts/install-deps.sh installs it (the man pages are made at build time)")
endif()
set(S2C_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR}/man1)  # tests/docs reads them here
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/man.stamp
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/generate.sh $<TARGET_FILE:s2c> ${S2C_MAN_DIR} ${PROJECT_VERSION}
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/man.stamp
  DEPENDS s2c ${CMAKE_CURRENT_SOURCE_DIR}/generate.sh
  COMMENT "man pages (help2man)" VERBATIM)
add_custom_target(s2c_man ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/man.stamp)
install(DIRECTORY ${S2C_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1.gz")
