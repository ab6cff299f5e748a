# apps: the `auger` executable. Each cmd_*.cpp registers one subcommand (AUGER_COMMAND) and
# links the module libraries it needs through AUGER_APP_LIBS below.
file(GLOB AUGER_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(auger main.cpp ${AUGER_COMMAND_SOURCES})
set(AUGER_APP_LIBS auger_core)
# auger_optimize is never linked into auger: Ipopt brings the sequential MUMPS (libdmumps_seq,
# with its fake MPI) whose symbols then shadow PETSc's parallel MUMPS, so `mpirun -np 2 auger fem`
# fails in the direct solver (PETSc reason -11; tests/cli/fem_mpi2.sh catches it). `auger optimize`
# (cmd_optimize.cpp) therefore hands over to the sibling executable auger-optimize below, which
# links Ipopt but no deal.II/PETSc and runs each DEM and FEM evaluation as a child `auger` process.
foreach(lib auger_meshes auger_io auger_dem auger_calibrate auger_coupling auger_fem auger_gap)
  if(TARGET ${lib})
    list(APPEND AUGER_APP_LIBS ${lib})
    string(TOUPPER ${lib} upper)
    target_compile_definitions(auger PRIVATE HAVE_${upper}=1)
  endif()
endforeach()
target_link_libraries(auger PRIVATE ${AUGER_APP_LIBS} CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX auger_warnings)

if(TARGET auger_optimize)
  add_executable(auger-optimize main.cpp optimize/cmd_optimize_study.cpp)
  target_link_libraries(auger-optimize PRIVATE auger_core auger_io auger_optimize CLI11::CLI11 spdlog::spdlog
                        OpenMP::OpenMP_CXX auger_warnings)
  target_compile_definitions(auger PRIVATE HAVE_AUGER_OPTIMIZER=1)
  add_dependencies(auger auger-optimize)  # `auger optimize` needs it beside itself
endif()
