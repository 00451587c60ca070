# hardware/twin: the MuJoCo twin that stands in for the Go2 (or a planar
# robot), the trackers and the human, speaking the hardware messages.
target_sources(s2c_hardware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/twin.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/human.cpp)
target_link_libraries(s2c_hardware PUBLIC s2c_console)
