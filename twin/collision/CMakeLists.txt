# Collision checking: the exact check (Bullet's GJK/EPA), the hybrid with the core's pierce-point
# test, the die as a solid (a shell of prisms, ray parity), the cell's broad phase (btDbvt), the
# motion check and the pierce points' eps_d calibrated on a cell. Bullet's collision library and
# LinearMath only.
pkg_check_modules(PROPS_COLLISION_BULLET REQUIRED bullet)

add_library(props_collision
  exact_check.cpp
  pair_check.cpp
  die_solid.cpp
  cell_collision.cpp
  pierce_calibration.cpp
)
add_library(props::collision ALIAS props_collision)
target_include_directories(props_collision SYSTEM PRIVATE ${PROPS_COLLISION_BULLET_INCLUDE_DIRS})
target_link_libraries(props_collision PUBLIC props::core PRIVATE BulletCollision LinearMath
                                                                 props_warnings)
