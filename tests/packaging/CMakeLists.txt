# Packaging: the Debian packages (lintian), the installed library with
# examples/embed_filter, and the shipped console configuration.
# Label `package`. After a full build: deb ~100 s (cpack + lintian), install ~40 s,
# console config ~5 s on 2 cores.
add_executable(make_test_filter make_test_filter.cpp)
target_link_libraries(make_test_filter PRIVATE s2c_filter)

add_test(NAME package_deb_lintian
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-deb.sh ${PROJECT_BINARY_DIR})
add_test(NAME package_install_embed_filter
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:make_test_filter> ${CMAKE_CXX_COMPILER})
add_test(NAME package_console_config
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-console-config.sh ${S2C_EXE} ${PROJECT_SOURCE_DIR})
set_tests_properties(package_deb_lintian package_install_embed_filter package_console_config
                     PROPERTIES LABELS package TIMEOUT 300)
