add_library(props_core
  error.cpp
  geometry.cpp
  polyhedron.cpp
  pierce_point.cpp
  primitives.cpp
  kinematics.cpp
  robot.cpp
  mesh.cpp
  workcell.cpp
  virtual_robot.cpp
  ik.cpp
  trajectory.cpp
  force_run.cpp
  tool_path.cpp
  point_grid.cpp
  die.cpp
  surface_patch.cpp
  contact_surface.cpp
  tool_mount.cpp
  robot_program.cpp
  export_gate.cpp
  calibration.cpp
  calibration_poses.cpp
  registration.cpp
  sha256.cpp
  file_name.cpp
  input_file.cpp
)
add_library(props::core ALIAS props_core)
target_include_directories(props_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(props_core PUBLIC Eigen3::Eigen PRIVATE props_warnings)
target_compile_definitions(props_core PUBLIC PROPS_VERSION="${PROJECT_VERSION}")
