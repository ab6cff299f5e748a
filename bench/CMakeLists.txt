# bench: Google Benchmark micro-benchmarks, bench/<module>/*.cpp -> bench_<module>.
# Whole-run benchmarks (the peer bed case) are `auger bench ...` subcommands; bench/compare-peers
# runs ours and the peers side by side.
find_package(benchmark REQUIRED)
file(GLOB module_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${module_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  if(NOT TARGET auger_${module})
    continue()
  endif()
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(srcs)
    add_executable(bench_${module} ${srcs})
    target_link_libraries(bench_${module} PRIVATE auger_${module} benchmark::benchmark benchmark::benchmark_main)
  endif()
endforeach()
