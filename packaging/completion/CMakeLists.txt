# Bash completion, generated at build time by `s2c completion bash` from the
# command line's own option lists (app/cmd_completion.cpp), so it cannot drift;
# installed where bash-completion loads it on demand.
# tests/docs/test_manuals.cpp runs it in bash.
set(S2C_COMPLETION_FILE ${CMAKE_CURRENT_BINARY_DIR}/s2c)  # tests/docs reads it here
add_custom_command(OUTPUT ${S2C_COMPLETION_FILE}
  COMMAND sh -c "\"$1\" completion bash > \"$2\"" sh $<TARGET_FILE:s2c> ${S2C_COMPLETION_FILE}.tmp
  COMMAND ${CMAKE_COMMAND} -E rename ${S2C_COMPLETION_FILE}.tmp ${S2C_COMPLETION_FILE}
  DEPENDS s2c COMMENT "bash completion" VERBATIM)
add_custom_target(s2c_completion ALL DEPENDS ${S2C_COMPLETION_FILE})
install(FILES ${S2C_COMPLETION_FILE} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
