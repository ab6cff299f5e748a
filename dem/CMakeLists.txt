# dem: the discrete element engine (no deal.II). Sources are globbed so that several people can
# add files; headers live beside them.
file(GLOB AUGER_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT AUGER_DEM_SOURCES)
  return()
endif()
add_library(auger_dem ${AUGER_DEM_SOURCES})
target_include_directories(auger_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_dem PUBLIC auger_core Eigen3::Eigen OpenMP::OpenMP_CXX spdlog::spdlog
                                PRIVATE auger_warnings)
foreach(dep auger_meshes auger_io)
  if(TARGET ${dep})
    target_link_libraries(auger_dem PUBLIC ${dep})
  endif()
endforeach()
target_compile_options(auger_dem PRIVATE $<$<CONFIG:Release>:-O3 -march=x86-64-v2>)
# The contact lanes (dem/pair_lanes.cpp): sqrt as the vector instruction and selects over both
# sides of a branch; no result changes (no -ffast-math, no FMA).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/pair_lanes.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
