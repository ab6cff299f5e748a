# io: HDF5 results files (series, snapshots, named arrays, the config as an attribute), VTK XML
# (.vtp, .vtu, .pvd), CSV reading, SVG plots. VTK and HDF5 stay private: the headers are plain C++.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
file(GLOB AUGER_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(auger_io ${AUGER_IO_SOURCES})
target_include_directories(auger_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_io PUBLIC auger_core Eigen3::Eigen
                               PRIVATE ${VTK_LIBRARIES} HDF5::HDF5 auger_warnings)
