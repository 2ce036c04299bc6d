# The pure control core: Eigen and the standard library only (no middleware, no clock,
# no global randomness). tests/core_purity_check.cmake enforces the first rule.
add_library(ddmr_core STATIC
  time.cpp
  config_error.cpp
  robot_params.cpp
  plant.cpp
  onboard_controller.cpp
  signals.cpp
  stations.cpp
  run_recorder.cpp
  sample_screen.cpp
  watchdog.cpp
  safe_mode.cpp
  netem_links.cpp
  linear_model.cpp
  design.cpp
  quasi_polynomial.cpp
  reference_model.cpp
  outer_layer.cpp
  scenario.cpp
  simulation.cpp
  growth_fit.cpp
  csv_writer.cpp
  netem.cpp
  loop_timing.cpp
)
target_include_directories(ddmr_core PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
