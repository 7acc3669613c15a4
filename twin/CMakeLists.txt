# One target per layer. The core links Eigen only; every adapter depends on the core, never the
# reverse (../shared/STYLE.md).
add_subdirectory(core)
add_subdirectory(hull)
add_subdirectory(collision)
add_subdirectory(urdf)
add_subdirectory(scenario)
add_subdirectory(db)
add_subdirectory(png)
add_subdirectory(cad)
add_subdirectory(physics)
add_subdirectory(render)
add_subdirectory(reference)
add_subdirectory(app)
