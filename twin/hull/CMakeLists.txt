# Convex hulls and convex decomposition of meshes, from Bullet's LinearMath and its HACD extra.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_library(PROPS_HACD_LIBRARY NAMES HACD REQUIRED)

add_library(props_hull convex_hull.cpp)
add_library(props::hull ALIAS props_hull)
target_link_libraries(props_hull PUBLIC props::core PRIVATE PkgConfig::BULLET ${PROPS_HACD_LIBRARY}
                                                            props_warnings)
