# Tool-path planning: patterns, fill, linking, tool axes and face order, on faces seen through
# the core's SurfacePatch. The core only: no OpenCASCADE (twin/cad gives it the faces).
add_library(props_toolpath
  surface_point.cpp
  raster_frame.cpp
  raster.cpp
  level_curves.cpp
  distance_field.cpp
  contour.cpp
  spiral.cpp
  fill.cpp
  tool_axis.cpp
  assemble.cpp
  ordering.cpp
  plan.cpp
  patterns.cpp
  options.cpp
)
add_library(props::toolpath ALIAS props_toolpath)
target_link_libraries(props_toolpath PUBLIC props::core PRIVATE props_warnings)
