# backend/foxglove: a Foxglove WebSocket server on the LCM bus (`s2c foxglove`).
#   s2c_foxglove_ws  the WebSocket transport: websocketpp (libwebsocketpp-dev)
#                    over standalone asio (libasio-dev), header-only. Its one
#                    source is C++17: websocketpp 0.8.2's headers are not
#                    valid C++20 (template-ids on constructors).
#   s2c_foxglove     the protocol (protocol.h), the derived scene and filter
#                    channels (scene.h) and the server (server.h).
find_path(S2C_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(S2C_ASIO_INCLUDE asio.hpp REQUIRED)

add_library(s2c_foxglove_ws STATIC ws_server.cpp)
set_target_properties(s2c_foxglove_ws PROPERTIES CXX_STANDARD 17)
target_include_directories(s2c_foxglove_ws SYSTEM PRIVATE ${S2C_WEBSOCKETPP_INCLUDE} ${S2C_ASIO_INCLUDE})
target_compile_definitions(s2c_foxglove_ws PRIVATE ASIO_STANDALONE)
target_link_libraries(s2c_foxglove_ws PUBLIC Threads::Threads)

add_library(s2c_foxglove STATIC protocol.cpp scene.cpp server.cpp)
target_link_libraries(s2c_foxglove PUBLIC s2c_comm s2c_game PRIVATE s2c_foxglove_ws)
