# Benchmark workloads and their scoring, for `props ik-bench`, `props ik-convergence` and
# `props collide-bench` (twin/app parses their flags and prints): programs that print numbers,
# never tests.
find_package(nlohmann_json 3 REQUIRED)

add_library(props_bench STATIC
  ik_bench.cpp
  ik_convergence.cpp
  collide_scoring.cpp
  random_pairs.cpp
  cell_pairs.cpp
  cell_queries.cpp
  cell_workload.cpp
  collide_bench.cpp
)
add_library(props::bench ALIAS props_bench)
target_link_libraries(props_bench PUBLIC props::core props::urdf props::scenario props::cad
                                         props::collision nlohmann_json::nlohmann_json
                                  PRIVATE props_warnings)
if(TARGET props::kdl_reference)
  target_link_libraries(props_bench PRIVATE props::kdl_reference)
endif()
