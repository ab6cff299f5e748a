# coupling: a drilling run's drill_loads.h5 (core/drill_loads_file.hpp) read into plain data;
# DEM per-triangle loads → conservative FE nodal forces; load windows from DEM time series;
# Archard wear → wear depth and life; blade surfaces in helix coordinates; SVG maps of blade
# fields and the .vtp of the DEM loads (io). No deal.II and no dem headers.
file(GLOB AUGER_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(auger_coupling ${AUGER_COUPLING_SOURCES})
target_include_directories(auger_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_coupling PUBLIC auger_core auger_meshes Eigen3::Eigen PRIVATE auger_io auger_warnings)
