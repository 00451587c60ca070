# backend/foxglove: the protocol's pure parts, the scene and filter channels,
# and the server on loopback with a WebSocket client written in the test.
s2c_add_test(test_foxglove SOURCES test_foxglove.cpp LIBS s2c_foxglove)

# `s2c foxglove` as a process: it serves and stops; bad input is one line, exit 2.
s2c_add_test(test_foxglove_cli SOURCES test_foxglove_cli.cpp LIBS s2c_foxglove LABELS e2e)
target_compile_definitions(test_foxglove_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_foxglove_cli s2c)

# The reference client: Foxglove's own FoxgloveClient (npm @foxglove/ws-protocol,
# pinned, with the `ws` package: node 20 has no global WebSocket) in
# foxglove_client.mjs, against the server on 127.0.0.1 bridged to memq://
# in the test's process. The setup test installs the pinned packages into the
# build tree (the one download these tests make); node and npm come from
# scripts/install-deps.sh.
find_program(S2C_NODE node REQUIRED)
find_program(S2C_NPM npm REQUIRED)
set(S2C_FOXGLOVE_NPM ${CMAKE_CURRENT_BINARY_DIR}/npm-foxglove)
add_test(NAME foxglove_npm_setup
         COMMAND ${S2C_NPM} install --prefix ${S2C_FOXGLOVE_NPM} --no-audit --no-fund --loglevel=error
                 @foxglove/ws-protocol@0.8.0 ws@8.18.0)
set_tests_properties(foxglove_npm_setup PROPERTIES FIXTURES_SETUP foxglove_npm LABELS e2e TIMEOUT 300)

add_executable(test_foxglove_client test_foxglove_client.cpp)
target_link_libraries(test_foxglove_client PRIVATE s2c_foxglove GTest::gtest GTest::gtest_main)
target_compile_definitions(test_foxglove_client PRIVATE S2C_NODE="${S2C_NODE}"
                           S2C_FOXGLOVE_NPM="${S2C_FOXGLOVE_NPM}"
                           S2C_FOXGLOVE_CLIENT="${CMAKE_CURRENT_SOURCE_DIR}/foxglove_client.mjs")
add_test(NAME FoxgloveClient.ReferenceClientDecodesARound COMMAND test_foxglove_client)
set_tests_properties(FoxgloveClient.ReferenceClientDecodesARound PROPERTIES
                     FIXTURES_REQUIRED foxglove_npm LABELS e2e TIMEOUT 120)
