# GoogleTest suites, one folder per source folder, plus end-to-end runs.
#   s2c_add_test(NAME SOURCES a.cpp b.cpp LIBS s2c_game LABELS unit)
find_package(GTest REQUIRED)
include(GoogleTest)

function(s2c_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # gtest_discover_tests cannot pass a list as one property value: several
  # labels become one ("e2e-slow"); `ctest -L` takes a regex, so -L slow and
  # -L e2e both still select it.
  string(REPLACE ";" "-" labels "${T_LABELS}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${T_TIMEOUT}
                       DISCOVERY_TIMEOUT 60)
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
