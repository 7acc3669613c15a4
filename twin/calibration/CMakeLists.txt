# Calibration as files: the measurement simulator, the robot's identification (the core's
# mathematics, the URDF adapter's reader and writer) and the die's registration on its exact
# faces (the CAD adapter).
add_library(props_calibration STATIC robot_calibration.cpp die_registration.cpp)
add_library(props::calibration ALIAS props_calibration)
target_link_libraries(props_calibration PUBLIC props::core props::files props::urdf
                                               props::collision props::cad
                                        PRIVATE props_warnings)
