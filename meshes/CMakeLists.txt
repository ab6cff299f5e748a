# meshes: triangle meshes (STL), simple walls (box, bin, plate), the parametric auger and the
# helicoid parametrisation of its blade. No deal.II here: the FE mesh is built in fem/ from
# meshes/helicoid.hpp. Sources are globbed so a file added here joins the library.
file(GLOB AUGER_MESHES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(auger_meshes ${AUGER_MESHES_SOURCES})
target_include_directories(auger_meshes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_meshes PUBLIC auger_core Eigen3::Eigen PRIVATE auger_warnings)
