# hardware/tracker: the overhead-camera tracking system (`s2c tracker`):
# ArUco fiducials (OpenCV 4.6's cv::aruco, Debian libopencv-contrib-dev)
# detected in camera frames, their field-frame poses (solvePnP with the
# calibrated intrinsics and camera-to-field transform), the chessboard and
# field-tag calibration, and the runner publishing TRACKER_POSE. May include
# backend/ only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
add_library(s2c_tracker STATIC calibration.cpp tracker.cpp calibrate.cpp runner.cpp)
target_link_libraries(s2c_tracker PUBLIC s2c_comm s2c_base ${OpenCV_LIBS} PRIVATE yaml-cpp)
# System headers: OpenCV is not ours to keep warning-free.
target_include_directories(s2c_tracker SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
