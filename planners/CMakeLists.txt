# The good path: the collision-marked polish points, the ladder over their orientations, the runs
# of free points and the OMPL repair of every move that is not polishing (see README.md). One
# target on the core, the collision library, the tool-path planner (the layout re-sets tool axes)
# and OMPL.
find_package(ompl REQUIRED)
find_package(Threads REQUIRED)

add_library(props_planners
  joint_planner.cpp
  air_moves.cpp
  good_path.cpp
  layout.cpp
)
add_library(props::planners ALIAS props_planners)
target_include_directories(props_planners PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(props_planners SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(props_planners PUBLIC props::core props::collision props::toolpath
                                            Threads::Threads
                                     PRIVATE ${OMPL_LIBRARIES} props_warnings)
