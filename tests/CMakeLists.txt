# tests: GoogleTest per module. tests/<module>/*.cpp become the executable test_<module>
# (linked to auger_<module>, CTest label <module>); files named slow_*.cpp become
# test_<module>_slow with the CTest label "slow", so `ctest -LE slow` runs the quick suite and `ctest -L slow` the long cases.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB module_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${module_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  if(NOT TARGET auger_${module})
    continue()
  endif()
  file(GLOB quick CONFIGURE_DEPENDS ${dir}/test_*.cpp)
  file(GLOB slow CONFIGURE_DEPENDS ${dir}/slow_*.cpp)
  file(GLOB support CONFIGURE_DEPENDS ${dir}/support_*.cpp)
  foreach(kind quick slow)
    if(NOT ${kind})
      continue()
    endif()
    set(exe test_${module})
    # One label each: gtest_discover_tests cannot pass a list-valued property through.
    set(labels ${module})
    if(kind STREQUAL "slow")
      set(exe test_${module}_slow)
      set(labels slow)
    endif()
    add_executable(${exe} ${${kind}} ${support})
    target_link_libraries(${exe} PRIVATE auger_${module} GTest::gtest GTest::gtest_main auger_warnings)
    target_compile_definitions(${exe} PRIVATE
      AUGER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AUGER_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
    # LSAN_OPTIONS only matters to the asan preset: leaks inside uninstrumented HDF5 (lsan.supp).
    gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${labels} ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  endforeach()
endforeach()

# Every C++ source follows the checked-in .clang-format (scripts/check-format; clang-format 14).
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format)
set_tests_properties(format PROPERTIES LABELS style)

# End-to-end checks of the executable: exit codes and summary keys (tests/cli/*.sh).
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${cli_tests})
  get_filename_component(name ${script} NAME_WE)
  if(name MATCHES "^(fem|optimize)_" AND NOT AUGER_WITH_FEM)
    continue()  # they run `auger fem` (the study's chain too), not built by the asan preset
  endif()
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:auger>
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli)
  if(name MATCHES "^slow_")
    set_tests_properties(cli.${name} PROPERTIES LABELS "cli;slow")
  endif()
endforeach()
