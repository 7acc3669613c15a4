# Robot models from URDF files (urdfdom), with link geometry made convex by props::hull.
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(CONSOLE_BRIDGE REQUIRED IMPORTED_TARGET console_bridge)
find_package(tinyxml2 REQUIRED)

add_library(props_urdf package_resolver.cpp urdf_loader.cpp urdf_writer.cpp)
add_library(props::urdf ALIAS props_urdf)
target_link_libraries(props_urdf PUBLIC props::core props::hull
                                 PRIVATE PkgConfig::URDFDOM PkgConfig::CONSOLE_BRIDGE tinyxml2::tinyxml2
                                         props_warnings)
