# lcm-spy for s2c's types (Debian 12's launcher does not start: see
# s2c-lcm-spy). When javac and Debian's liblcm-java are present, the build
# writes s2c_lcmtypes.jar (lcm-gen --java on assets/lcmtypes, compiled against
# lcm.jar) and a copy of the wrapper beside it in this build folder:
#   BUILD/packaging/lcm-spy/s2c-lcm-spy --lcm-url=URL
# Neither is installed nor packaged (Java is no dependency of s2c); without
# javac or lcm.jar nothing is built and `s2c lcm spy` is the bus inspector.
find_program(S2C_JAVAC javac)
find_program(S2C_JAR jar)
find_file(S2C_LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(NOT S2C_JAVAC OR NOT S2C_JAR OR NOT S2C_LCM_JAR)
  message(STATUS "lcm-spy: no javac/jar or /usr/share/java/lcm.jar (liblcm-java): s2c_lcmtypes.jar is not built")
  return()
endif()
file(GLOB S2C_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/assets/lcmtypes/*.lcm)
set(jar ${CMAKE_CURRENT_BINARY_DIR}/s2c_lcmtypes.jar)
set(work ${CMAKE_CURRENT_BINARY_DIR}/java)
add_custom_command(OUTPUT ${jar}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${work}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${work}/src ${work}/classes
  COMMAND ${LCM_GEN} --java --jpath ${work}/src ${S2C_LCM_FILES}
  COMMAND sh -c "\"$1\" -nowarn -encoding UTF-8 -d \"$2\" -cp \"$3\" $(find \"$4\" -name '*.java')"
          sh ${S2C_JAVAC} ${work}/classes ${S2C_LCM_JAR} ${work}/src
  COMMAND ${S2C_JAR} cf ${jar}.tmp -C ${work}/classes .
  COMMAND ${CMAKE_COMMAND} -E rename ${jar}.tmp ${jar}
  DEPENDS ${S2C_LCM_FILES}
  COMMENT "lcm-spy: s2c_lcmtypes.jar (lcm-gen --java, javac)" VERBATIM)
add_custom_target(s2c_lcmtypes_jar ALL DEPENDS ${jar})
configure_file(s2c-lcm-spy ${CMAKE_CURRENT_BINARY_DIR}/s2c-lcm-spy COPYONLY)
set(S2C_LCMTYPES_JAR_FILE ${jar} PARENT_SCOPE)
# The wrapper starts lcm-spy with every type (a virtual display, 5 s).
find_file(S2C_JCHART_JAR jchart2d.jar PATHS /usr/share/java NO_DEFAULT_PATH)
find_program(S2C_XVFB_RUN xvfb-run)
if(S2C_BUILD_TESTS AND S2C_JCHART_JAR AND S2C_XVFB_RUN)
  set(ntypes 0)
  foreach(f ${S2C_LCM_FILES})
    file(STRINGS ${f} structs REGEX "^[ \t]*struct[ \t]+")
    list(LENGTH structs n)
    math(EXPR ntypes "${ntypes} + ${n}")
  endforeach()
  add_test(NAME lcm_spy_wrapper
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-s2c-lcm-spy.sh ${CMAKE_CURRENT_BINARY_DIR}/s2c-lcm-spy ${ntypes})
  set_tests_properties(lcm_spy_wrapper PROPERTIES LABELS lcm-spy TIMEOUT 60)
endif()
