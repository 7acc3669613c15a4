# KDL as a side-by-side reference for `props ik-bench` (and the tests): never used to compute a
# result of PROPS. kdl_parser's pkg-config file is broken, so the libraries are named directly.
find_path(PROPS_KDL_INCLUDE kdl/chain.hpp)
find_path(PROPS_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp)
find_library(PROPS_KDL_LIBRARY orocos-kdl)
find_library(PROPS_KDL_PARSER_LIBRARY kdl_parser)
if(PROPS_KDL_INCLUDE AND PROPS_KDL_PARSER_INCLUDE AND PROPS_KDL_LIBRARY AND PROPS_KDL_PARSER_LIBRARY)
  add_library(props_kdl_reference kdl_reference.cpp)
  add_library(props::kdl_reference ALIAS props_kdl_reference)
  target_include_directories(props_kdl_reference SYSTEM PRIVATE ${PROPS_KDL_INCLUDE} ${PROPS_KDL_PARSER_INCLUDE})
  target_link_libraries(props_kdl_reference PUBLIC props::core
                        PRIVATE ${PROPS_KDL_PARSER_LIBRARY} ${PROPS_KDL_LIBRARY} -lurdfdom_model props_warnings)
  target_compile_definitions(props_kdl_reference PUBLIC PROPS_HAVE_KDL=1)
  set(PROPS_HAVE_KDL ON PARENT_SCOPE)
else()
  message(STATUS "KDL not found: props ik-bench reports no KDL reference figures")
  set(PROPS_HAVE_KDL OFF PARENT_SCOPE)
endif()
