# coupling: DEM per-triangle loads (plain data) → conservative FE nodal forces; load windows from
# DEM time series; Archard wear → wear depth and life; SVG maps of blade fields (io for the
# ticks). No deal.II and no dem headers.
file(GLOB AUGER_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(auger_coupling ${AUGER_COUPLING_SOURCES})
target_include_directories(auger_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_coupling PUBLIC auger_core Eigen3::Eigen PRIVATE auger_io auger_warnings)
