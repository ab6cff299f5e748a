# calibrate: experimental designs, least-squares response surfaces, ANOVA and target
# optimisation (statistics, DEM-free), plus the DEM-driven calibration workflow. Sources are
# globbed so that the workflow can be added beside the statistics.
file(GLOB AUGER_CALIBRATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT AUGER_CALIBRATE_SOURCES)
  return()
endif()
add_library(auger_calibrate ${AUGER_CALIBRATE_SOURCES})
target_include_directories(auger_calibrate PUBLIC ${PROJECT_SOURCE_DIR})
# Boost.Math (header-only) gives the F and t distributions for p-values and intervals.
target_link_libraries(auger_calibrate PUBLIC auger_core Eigen3::Eigen
                                      PRIVATE Boost::headers fmt::fmt auger_warnings)
if(TARGET auger_io)
  target_link_libraries(auger_calibrate PUBLIC auger_io)
endif()
