# gap: sim-to-real gap diagnosis (where, which effect, how far) against an abstract
# CaseSimulator; dem_simulator.cpp runs the DEM drilling scenario (auger_dem), the analytic
# drilling simulator is a test double in tests/gap/support_analytic_simulator.*.
# The effect fits use a local bounded Levenberg-Marquardt (least_squares.cpp), not optimize/'s
# surrogates: every effect has at most two parameters and the simulator is evaluated directly
# (post-processing effects reuse one baseline run per case).
add_library(auger_gap
  dem_simulator.cpp
  diagnosis.cpp
  effects.cpp
  features.cpp
  least_squares.cpp
  measured.cpp
  report.cpp
  signals.cpp
  surrogate.cpp)
target_include_directories(auger_gap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auger_gap
  PUBLIC auger_core nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE auger_dem auger_io auger_warnings fmt::fmt spdlog::spdlog Boost::headers)
