# The `props` command: the user interface, one file per subcommand.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(props_app STATIC
  commands.cpp
  info_command.cpp
  fk_command.cpp
  run_command.cpp
  ik_command.cpp
  ik_bench_command.cpp
  ik_convergence_command.cpp
  db_command.cpp
  simulate_command.cpp
  import_command.cpp
  toolpath_command.cpp
  collide_command.cpp
  pair_file.cpp
  collide_bench_command.cpp
  render_command.cpp
  video_command.cpp
  plan_command.cpp
  check_command.cpp
  plot_command.cpp
  export_command.cpp
  layout_command.cpp
  calibrate_command.cpp
)
target_link_libraries(props_app PUBLIC props::pipeline props::calibration props::core props::urdf props::scenario props::db props::png props::cad
                                       props::collision props::physics props::render props::bench
                                       CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE props_warnings)

add_executable(props main.cpp)
# KDL (ik-bench's reference) and OMPL (the good path's planners) both export weak instances of
# Eigen's JacobiSVD, built differently: whichever loads first serves both, and OMPL's breaks
# KDL's solver (an Eigen assertion in `props ik-bench`). KDL is loaded first; OMPL's plans are
# the same bit for bit either way (checked on scenarios/obstacle.yaml).
if(PROPS_KDL_LIBRARY)
  target_link_libraries(props PRIVATE -Wl,--no-as-needed ${PROPS_KDL_LIBRARY} -Wl,--as-needed)
endif()
target_link_libraries(props PRIVATE props_app props_warnings)
set_target_properties(props PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
