# training/: stage 1 synthesis, stage 2 IPPO + safe-RL baselines, tournament,
# ratings, reports. One library; each concept folder adds its sources here.
add_library(s2c_training STATIC)
target_link_libraries(s2c_training PUBLIC s2c_backend)
foreach(part arena eval ppo safe synthesis experiment walker exploit)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
# A static library needs at least one source.
target_sources(s2c_training PRIVATE training.cpp)
