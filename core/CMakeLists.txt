# core: errors, strict config, atomic files, progress, logging, RNG seeding.
# The built-in default config is examples/default.toml, compiled in.
set(AUGER_DEFAULT_TOML ${PROJECT_SOURCE_DIR}/examples/default.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AUGER_DEFAULT_TOML})
file(READ ${AUGER_DEFAULT_TOML} AUGER_DEFAULT_TOML_TEXT)
configure_file(default_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_config.cpp @ONLY)
configure_file(version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(auger_core
  config.cpp
  config_rules.cpp
  files.cpp
  keyed_files.cpp
  least_squares_fit.cpp
  progress.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_config.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
target_include_directories(auger_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_core
  PUBLIC PkgConfig::TOMLPP fmt::fmt nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE auger_warnings
  # PUBLIC: every module logs through the one compiled spdlog registry (a header-only copy in a
  # module would keep its own default logger and print to stdout, breaking --json).
  PUBLIC spdlog::spdlog)
