# ui/: headless frames (EGL), the filter tint, videos read back with OpenCV,
# skins, the operator panel driven through ImGui's IO, s2c ctl against a fake
# console over memq://; and, end to end, the s2c ui / ctl / render commands
# and the window under Xvfb.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
find_package(glfw3 3.3 REQUIRED)
s2c_add_test(test_ui
  SOURCES test_render.cpp test_live_state.cpp test_video.cpp test_skin.cpp test_panel.cpp
          test_ctl.cpp
  LIBS s2c_ui ${OpenCV_LIBS})
target_include_directories(test_ui SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# UiLive: the console, the UI and s2c ctl as processes over udpm://, inside the
# private network namespace (test ui_live_in_netns, label `lcm`).
s2c_add_test(test_ui_cli SOURCES test_cli_ui.cpp LIBS s2c_base ${OpenCV_LIBS} LABELS e2e
             NETNS UiLive NETNS_TEST ui_live_in_netns)
target_include_directories(test_ui_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_ui_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_ui_cli s2c)
