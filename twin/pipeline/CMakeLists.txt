# The run as a pipeline of stages (twin/pipeline/pipeline.h): the only target that knows the
# order of the stages, and what the stages and the commands share (reports, CSV, the render
# support, the run folder's files).
find_package(nlohmann_json 3 REQUIRED)

add_library(props_pipeline STATIC
  pipeline.cpp
  cell_model.cpp
  stage.cpp
  progress.cpp
  store_stages.cpp
  trajectory_stage.cpp
  trajectory_file.cpp
  collision_stage.cpp
  physics_stage.cpp
  render_stages.cpp
  render_support.cpp
  summary.cpp
  report.cpp
  metrics.cpp
  replay.cpp
  run_report.cpp
  program_export.cpp
  export_stage.cpp
  layout_pictures.cpp
  calibration_reports.cpp
)
add_library(props::pipeline ALIAS props_pipeline)
target_link_libraries(props_pipeline PUBLIC props::core props::files props::urdf props::scenario props::db
                                            props::png props::cad props::collision props::physics
                                            props::render props::planners props::export
                                            nlohmann_json::nlohmann_json
                                     PRIVATE props_warnings)
