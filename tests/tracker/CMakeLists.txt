# tracker/: the overhead-camera fiducial tracker (hardware/tracker): its
# calibration files, poses and samples from projected corners, chessboard and
# field calibration; and against frames rendered headless (EGL) with tag
# textures on both players: accuracy across the field, occlusion, `run` over
# a folder publishing TRACKER_POSE on memq://.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
s2c_add_test(test_tracker SOURCES test_tracker.cpp test_tracking_render.cpp
             LIBS s2c_tracker s2c_ui ${OpenCV_LIBS})
target_include_directories(test_tracker SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# s2c tracker calibrate / run / marker as a process, on rendered and synthetic images.
s2c_add_test(test_cli_tracker SOURCES test_cli_tracker.cpp LIBS s2c_tracker s2c_ui ${OpenCV_LIBS} LABELS e2e)
target_include_directories(test_cli_tracker SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_cli_tracker PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_cli_tracker s2c)

# A whole console + twin round on camera tracking (tests/console's in-process rig).
s2c_add_test(test_tracker_live SOURCES test_tracker_live.cpp
             LIBS s2c_tracker s2c_ui s2c_console s2c_hardware s2c_sim s2c_training ${OpenCV_LIBS})
target_include_directories(test_tracker_live SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
