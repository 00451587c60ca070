target_sources(s2c_training PRIVATE experiment.cpp ablations.cpp plan.cpp)
# The experiment spreads its items over MPI ranks (backend/dist).
target_link_libraries(s2c_training PUBLIC s2c_dist)
