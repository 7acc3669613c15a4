# The die from CAD: IGES, STEP and STL through OpenCASCADE, meshing, and its exact faces as
# surface patches for the tool-path planner (twin/toolpath). OpenCASCADE's CMake config needs
# libtbb-dev to be installed to link.
find_package(OpenCASCADE REQUIRED)

set(PROPS_OCCT_LIBRARIES TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo TKTopAlgo TKPrim
                         TKBO TKBool TKFillet TKOffset TKMesh TKShHealing TKXSBase TKIGES TKSTEP
                         TKSTEPBase TKSTL)

# OpenCASCADE as one interface target, for this adapter and for the tests that use it as a
# reference.
add_library(props_occt INTERFACE)
target_include_directories(props_occt SYSTEM INTERFACE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(props_occt INTERFACE ${PROPS_OCCT_LIBRARIES})

add_library(props_cad die_import.cpp face_geometry.cpp face_patch.cpp tool_paths.cpp)
add_library(props::cad ALIAS props_cad)
target_link_libraries(props_cad PUBLIC props::core props::toolpath PRIVATE props::process props_occt props_warnings)

# The phone-cover die of models/dies/phone_cover, modelled with OpenCASCADE.

# The phone-cover die of models/dies/phone_cover, modelled with OpenCASCADE.
add_executable(props_make_phone_cover make_phone_cover.cpp)
target_link_libraries(props_make_phone_cover PRIVATE props_occt props_warnings)
set_target_properties(props_make_phone_cover PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
