# fem: linear elasticity of the helical blade (deal.II + PETSc + p4est, MPI).
# Only elasticity.cpp includes deal.II; the public headers are plain C++. deal.II's own compile
# flags (DEAL_II_SETUP_TARGET) would force -std=c++17 on the target, so the include folders and
# the release library are wired by hand.
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
# auger_fem is static: tests/ and apps/ link deal.II through it and must see the imported
# target (with its TBB, PETSc, p4est, MPI link interface), not a bare -ldeal.ii.
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})  # defines the imported deal.ii / deal.ii.g targets
endif()
set_target_properties(${DEAL_II_TARGET_RELEASE} PROPERTIES IMPORTED_GLOBAL TRUE)

add_library(auger_fem
  blade.cpp
  elasticity.cpp
  plate_theory.cpp
  verification.cpp)
target_include_directories(auger_fem SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(auger_fem
  PUBLIC auger_core auger_meshes
  PRIVATE ${DEAL_II_TARGET_RELEASE} MPI::MPI_CXX spdlog::spdlog auger_warnings)
# GCC 12 reports a false -Wrestrict inside Boost.Iostreams' gzip writer, inlined from deal.II's
# headers into this file (GCC bug 105329); nothing of ours is involved.
set_source_files_properties(elasticity.cpp PROPERTIES COMPILE_OPTIONS -Wno-restrict)
