# optimize: design space, space-filling designs, surrogates with gradients, the Ipopt TNLP
# adapter, the trust-region surrogate loop, batch evaluation (threads, MPI) and the evaluation
# store (atomically rewritten JSON, so a killed study resumes without redoing work).
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Threads REQUIRED)

add_library(auger_optimize
  design.cpp
  latin_hypercube.cpp
  surrogate.cpp
  ipopt_adapter.cpp
  store.cpp
  batch.cpp
  trust_region.cpp
  study.cpp
  torque_table.cpp
  child_process.cpp
  drill_chain.cpp
  report.cpp)
# MPI before Ipopt, on purpose: Debian's libdmumps_seq (Ipopt's linear solver) exports a fake
# MPI_Comm_rank that returns 0; listed first it would win the symbol lookup, and every rank of
# `mpirun -np K auger optimize` would think it is rank 0 (both ranks then ran the study).
target_link_libraries(auger_optimize
  PUBLIC auger_core auger_io Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE MPI::MPI_CXX PkgConfig::IPOPT Threads::Threads spdlog::spdlog fmt::fmt auger_warnings)

# A small MPI program for the two-rank batch test (tests/optimize/test_mpi_batch.cpp runs it
# under mpirun); built beside the test executables in bin/.
if(AUGER_BUILD_TESTS)
  add_executable(optimize_mpi_probe ${PROJECT_SOURCE_DIR}/tests/optimize/mpi_probe_main.cpp)
  target_link_libraries(optimize_mpi_probe PRIVATE auger_optimize MPI::MPI_CXX auger_warnings)
endif()
