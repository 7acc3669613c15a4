# Offscreen rendering: OpenGL 3.3 core on EGL without a window (a GPU through the EGL device
# platform, else Mesa's surfaceless llvmpipe), images (props::png) and video (the ffmpeg program).
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

add_library(props_render
  scene.cpp
  camera.cpp
  path_colors.cpp
  cell_scene.cpp
  caption.cpp
  video_writer.cpp
  image_check.cpp
  egl_context.cpp
  gl_renderer.cpp
)
add_library(props::render ALIAS props_render)
target_link_libraries(props_render PUBLIC props::core props::png
                                   PRIVATE OpenGL::OpenGL OpenGL::EGL props_warnings)
