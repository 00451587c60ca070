# MuJoCo worlds from assets/, robot models, observations, vectorized environments.
add_library(s2c_sim STATIC
  world.cpp observation.cpp env.cpp snapshot.cpp vec_env.cpp scripted.cpp controllers.cpp trajectory.cpp
  robots/registry.cpp robots/planar_body.cpp
  robots/go2/go2.cpp robots/go2/gait.cpp robots/go2walk/walker.cpp robots/go2walk/go2walk.cpp
  robots/planar/planar.cpp robots/human/human.cpp)
find_package(tinyxml2 QUIET)
if(TARGET tinyxml2::tinyxml2)
  set(S2C_TINYXML2 tinyxml2::tinyxml2)
else()
  set(S2C_TINYXML2 tinyxml2)
endif()
target_link_libraries(s2c_sim PUBLIC s2c_policy s2c_game s2c_base mujoco::mujoco PRIVATE ${S2C_TINYXML2})
