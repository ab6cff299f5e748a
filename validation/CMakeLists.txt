# validation: the driver of the sub-model cross-checks against LIGGGHTS (validation/README.md).
# Links the dem library only; the peers are not a build dependency.
if(TARGET auger_dem)
  add_executable(crosscheck_dem crosscheck_dem.cpp)
  target_link_libraries(crosscheck_dem PRIVATE auger_dem auger_warnings)
  target_compile_options(crosscheck_dem PRIVATE $<$<CONFIG:Release>:-O3>)
endif()
