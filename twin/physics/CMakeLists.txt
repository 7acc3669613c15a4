# The physics twin: the cell in Bullet (btMultiBody robot, compliant tool, static die and parts)
# and recorded, validated runs of tool paths.
pkg_check_modules(PROPS_BULLET REQUIRED IMPORTED_TARGET bullet)

add_library(props_physics physics_cell.cpp simulate.cpp)
add_library(props::physics ALIAS props_physics)
target_link_libraries(props_physics PUBLIC props::core PRIVATE PkgConfig::PROPS_BULLET props_warnings)
