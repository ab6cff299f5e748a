# io: HDF5, VTK XML, CSV, SVG plots.
# NOTE: recreated at 15:38 UTC by the dem contact-laws engineer after a script of mine deleted
# the untracked original by mistake; the io owner should check it against their version.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
file(GLOB AUGER_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(auger_io ${AUGER_IO_SOURCES})
target_include_directories(auger_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_io PUBLIC auger_core Eigen3::Eigen
                               PRIVATE ${VTK_LIBRARIES} HDF5::HDF5 auger_warnings)
