# The relational database (SQLite): dies, cell devices and simulation data at task level.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
add_library(props_db database.cpp schema.cpp)
add_library(props::db ALIAS props_db)
target_link_libraries(props_db PUBLIC props::core PRIVATE PkgConfig::SQLITE3 props_warnings)
