# PNG files (libpng): figures now, rendered frames later.
find_package(PNG REQUIRED)
add_library(props_png png_writer.cpp png_reader.cpp chart.cpp bitmap_font.cpp)
add_library(props::png ALIAS props_png)
target_link_libraries(props_png PUBLIC props::core PRIVATE PNG::PNG props_warnings)
