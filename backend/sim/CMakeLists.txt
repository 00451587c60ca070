# MuJoCo worlds from assets/, robot models, observations, vectorized environments.
# Every robot model is a folder robots/NAME/ of its own sources, found here:
# adding one is its folder, its MJCF and its line in robots/registry.cpp
# (docs/ARCHITECTURE.md).
file(GLOB S2C_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robots/*/*.cpp)
add_library(s2c_sim STATIC
  world.cpp observation.cpp env.cpp snapshot.cpp vec_env.cpp scripted.cpp controllers.cpp trajectory.cpp
  robots/registry.cpp robots/planar_body.cpp ${S2C_ROBOT_SOURCES})
find_package(tinyxml2 QUIET)
if(TARGET tinyxml2::tinyxml2)
  set(S2C_TINYXML2 tinyxml2::tinyxml2)
else()
  set(S2C_TINYXML2 tinyxml2)
endif()
target_link_libraries(s2c_sim PUBLIC s2c_policy s2c_game s2c_base mujoco::mujoco PRIVATE ${S2C_TINYXML2})
