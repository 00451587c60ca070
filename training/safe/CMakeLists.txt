# Every method is a folder NAME/ of its own sources, found here: adding a
# method is its folder and its line in registry.cpp (docs/ARCHITECTURE.md).
file(GLOB S2C_SAFE_METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
target_sources(s2c_training PRIVATE registry.cpp ${S2C_SAFE_METHOD_SOURCES})
