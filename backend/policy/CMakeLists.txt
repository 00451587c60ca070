# Deployed task policies: normalizer + Gaussian actor + metadata.
add_library(s2c_policy STATIC task_policy.cpp)
target_link_libraries(s2c_policy PUBLIC s2c_nn s2c_base)
# The deploy manifest (JSON) beside the policies it lists. Not part of the
# robot-side decision path that tests/cross builds for aarch64 (which has no
# nlohmann target): there the library is the task policy alone.
if(TARGET nlohmann_json::nlohmann_json)
  target_sources(s2c_policy PRIVATE manifest.cpp)
  target_link_libraries(s2c_policy PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
endif()
