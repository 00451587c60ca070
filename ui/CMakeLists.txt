# ui/: the operator UI (s2c ui / ctl / render): the field drawn with MuJoCo's
# renderer and overlays, headless through EGL or in a GLFW window with a Dear
# ImGui operator panel; videos and screenshots through OpenCV; skins through
# assimp. Includes backend/ only.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
find_package(assimp REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(tinyxml2 QUIET)
if(TARGET tinyxml2::tinyxml2)
  set(S2C_UI_TINYXML2 tinyxml2::tinyxml2)
else()
  set(S2C_UI_TINYXML2 tinyxml2)
endif()

add_library(s2c_ui STATIC
  live_state.cpp scene.cpp skin.cpp gl_context.cpp renderer.cpp video.cpp operator.cpp camera_view.cpp
  panel.cpp ctl.cpp replay.cpp app.cpp config.cpp)
target_link_libraries(s2c_ui
  PUBLIC s2c_sim s2c_comm s2c_game s2c_base mujoco::mujoco PkgConfig::IMGUI
  PRIVATE OpenGL::EGL OpenGL::OpenGL glfw ${S2C_UI_TINYXML2} ${OpenCV_LIBS}
          $<IF:$<TARGET_EXISTS:assimp::assimp>,assimp::assimp,assimp>)
# System headers: imgui and OpenCV are not ours to keep warning-free.
target_include_directories(s2c_ui SYSTEM PUBLIC ${IMGUI_INCLUDE_DIRS} PRIVATE ${OpenCV_INCLUDE_DIRS})
