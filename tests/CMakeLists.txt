# GoogleTest suites, one folder per source folder, plus end-to-end runs.
#   s2c_add_test(NAME SOURCES a.cpp b.cpp LIBS s2c_game LABELS unit)
find_package(GTest REQUIRED)
include(GoogleTest)
# Tests read fixtures from the source tree; the product itself finds it only at
# run time (backend/base/paths.cpp), so this is defined for tests alone.
add_compile_definitions(S2C_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# s2c_add_test(NAME SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s]
#              [NETNS Suite... NETNS_TEST name])
# NETNS: test suites of the binary that use the real udpm:// or DDS transport.
# They are not registered on their own (outside a loopback-only namespace they
# could not run); one test NETNS_TEST (label `lcm`) runs them all inside
# tests/tools/lcm-netns instead.
include(${CMAKE_CURRENT_LIST_DIR}/tools/lcm-netns.cmake)
function(s2c_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT;NETNS_TEST" "SOURCES;LIBS;LABELS;NETNS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(filter "*")
  if(T_NETNS)
    list(TRANSFORM T_NETNS APPEND ".*")
    string(REPLACE ";" ":" netns_filter "${T_NETNS}")
    set(filter "-${netns_filter}")
    add_test(NAME ${T_NETNS_TEST}
             COMMAND ${S2C_LCM_NETNS_EXE} -- $<TARGET_FILE:${name}> --gtest_filter=${netns_filter})
    set_tests_properties(${T_NETNS_TEST} PROPERTIES LABELS lcm TIMEOUT 180
                         ENVIRONMENT S2C_REQUIRE_NETNS=1)
  endif()
  # gtest_discover_tests cannot pass a list as one property value: several
  # labels become one ("e2e-slow"); `ctest -L` takes a regex, so -L slow and
  # -L e2e both still select it.
  string(REPLACE ";" "-" labels "${T_LABELS}")
  gtest_discover_tests(${name} TEST_FILTER "${filter}" PROPERTIES LABELS "${labels}"
                       TIMEOUT ${T_TIMEOUT} DISCOVERY_TIMEOUT 60)
endfunction()

# The built executable, for end-to-end tests that run `s2c ...`.
set(S2C_EXE $<TARGET_FILE:s2c>)

file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child ${children})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
