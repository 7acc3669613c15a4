# Files: written whole or not at all, folders published whole, numeric CSV. The core and the
# standard library only, so the rooms that write files (the pipeline, calibration, the commands)
# need no renderer, Bullet or OMPL for it.
add_library(props_files STATIC atomic_file.cpp csv.cpp)
add_library(props::files ALIAS props_files)
target_link_libraries(props_files PUBLIC props::core PRIVATE props_warnings)
