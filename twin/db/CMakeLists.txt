# The relational database (SQLite): dies, cell devices and simulation data at task level; run
# samples stored compactly (zlib, sample_codec.h).
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
find_package(ZLIB REQUIRED)
add_library(props_db database.cpp schema.cpp sample_codec.cpp)
add_library(props::db ALIAS props_db)
target_link_libraries(props_db PUBLIC props::core PRIVATE PkgConfig::SQLITE3 ZLIB::ZLIB props_warnings)
