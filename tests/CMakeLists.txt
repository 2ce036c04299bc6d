# Test tiers (ctest labels), each in the folder of its name: unit (pure core), sim (the
# in-process closed loop), tool (the ddmr-sim binary and the plot scripts end to end,
# tests/tools), dds (the DDS layer in one process), app (the nodes' real-time helpers in
# one process), integration (the three processes),
# engine (the compose demo on a Docker engine), docs (links and the README's commands,
# tests/docs). tests/inject, tests/intruder and
# tests/security hold helpers of the integration tests. Every test has a timeout.
include(GoogleTest)
# NO_PRETTY_VALUES: a parameterised test is named by its suite's name generator
# (".../default_robot"), without gtest's "# GetParam() = ..." dump of the value.

function(ddmr_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ddmr_core GTest::gtest_main)
  gtest_discover_tests(${name} NO_PRETTY_VALUES PROPERTIES LABELS unit TIMEOUT 60 DISCOVERY_TIMEOUT 30)
endfunction()

# A unit test whose cases search (tens of seconds alone): a timeout that holds with the
# two cores shared by a parallel run.
function(ddmr_slow_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ddmr_core GTest::gtest_main)
  gtest_discover_tests(${name} NO_PRETTY_VALUES PROPERTIES LABELS unit TIMEOUT 300 DISCOVERY_TIMEOUT 30)
endfunction()

function(ddmr_sim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ddmr_core GTest::gtest_main)
  gtest_discover_tests(${name} NO_PRETTY_VALUES PROPERTIES LABELS sim TIMEOUT 300 DISCOVERY_TIMEOUT 30)
endfunction()

ddmr_unit_test(test_robot_model unit/test_robot_model.cpp)
ddmr_unit_test(test_quasi_polynomial unit/test_quasi_polynomial.cpp)
ddmr_unit_test(test_design unit/test_design.cpp)
ddmr_unit_test(test_reference_model unit/test_reference_model.cpp)
ddmr_unit_test(test_delay_history unit/test_delay_history.cpp)
ddmr_unit_test(test_ring_deque unit/test_ring_deque.cpp)
ddmr_unit_test(test_scenario unit/test_scenario.cpp)
target_compile_definitions(test_scenario PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ddmr_unit_test(test_growth_fit unit/test_growth_fit.cpp)
ddmr_unit_test(test_linearised_loop unit/test_linearised_loop.cpp)
ddmr_unit_test(test_loopback_rebuild unit/test_loopback_rebuild.cpp)
ddmr_unit_test(test_command_rebuild unit/test_command_rebuild.cpp)
target_compile_definitions(test_command_rebuild PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ddmr_unit_test(test_uplink_rebuild unit/test_uplink_rebuild.cpp)
target_compile_definitions(test_uplink_rebuild PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ddmr_unit_test(test_netem unit/test_netem.cpp)
ddmr_unit_test(test_loop_timing unit/test_loop_timing.cpp)
ddmr_unit_test(test_sample_screen unit/test_sample_screen.cpp)
ddmr_unit_test(test_watchdog unit/test_watchdog.cpp)
ddmr_unit_test(test_safe_mode unit/test_safe_mode.cpp)
ddmr_unit_test(test_single_writer unit/test_single_writer.cpp)
# The node cores' protocol rules, on recording fakes of their ports (unit/node_fakes.hpp).
ddmr_unit_test(test_lockstep_promises unit/test_lockstep_promises.cpp)
ddmr_unit_test(test_agreement unit/test_agreement.cpp)
ddmr_unit_test(test_node_cores unit/test_node_refusals.cpp unit/test_node_timing.cpp)
foreach(t test_lockstep_promises test_agreement test_node_cores)
  target_compile_definitions(${t} PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The real-time path allocates nothing per cycle (a counting global operator new;
# exported symbols so that a failure's call stacks name the functions).
ddmr_unit_test(test_no_allocation unit/test_no_allocation.cpp)
target_compile_definitions(test_no_allocation PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(test_no_allocation PROPERTIES ENABLE_EXPORTS ON)
ddmr_unit_test(test_summary_json unit/test_summary_json.cpp)
target_link_libraries(test_summary_json PRIVATE ddmr_report)
ddmr_slow_unit_test(test_synthesis unit/test_synthesis.cpp)
target_link_libraries(test_synthesis PRIVATE ddmr_synthesis)
target_compile_definitions(test_synthesis PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The DDS-Security credential check, on files the openssl command line makes.
add_executable(test_credentials unit/test_credentials.cpp)
target_link_libraries(test_credentials PRIVATE ddmr_security GTest::gtest_main)
target_compile_definitions(test_credentials PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_credentials NO_PRETTY_VALUES PROPERTIES LABELS unit TIMEOUT 60 DISCOVERY_TIMEOUT 30)
ddmr_sim_test(test_closed_loop sim/test_closed_loop.cpp)
target_compile_definitions(test_closed_loop PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ddmr_sim_test(test_faults_closed_loop sim/test_faults_closed_loop.cpp)
target_compile_definitions(test_faults_closed_loop PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ddmr_sim_test(test_robustness sim/test_robustness.cpp)
ddmr_sim_test(test_sample_rates sim/test_sample_rates.cpp)
target_compile_definitions(test_sample_rates PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_robustness PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The core's layering on its include lines: no middleware, each folder only the folders
# below it, yaml-cpp only inside config/, the mathematics on the standard library and Eigen.
add_test(NAME core_layering
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/core_layering_check.cmake)
set_tests_properties(core_layering PROPERTIES LABELS unit TIMEOUT 30)

# The tools end to end: the simulator binary and the plot scripts.
add_test(NAME ddmr_sim_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_ddmr_sim.sh $<TARGET_FILE:ddmr-sim>)
add_test(NAME plot_scripts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_plots.sh)
add_test(NAME ddmr_design_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_ddmr_design.sh $<TARGET_FILE:ddmr-design> $<TARGET_FILE:ddmr-sim>)
add_test(NAME ddmr_robust_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_ddmr_robust.sh $<TARGET_FILE:ddmr-robust>)
set_tests_properties(ddmr_sim_end_to_end plot_scripts ddmr_design_end_to_end ddmr_robust_end_to_end PROPERTIES LABELS tool TIMEOUT 300)
add_test(NAME ddmr_study_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_ddmr_study.sh $<TARGET_FILE:ddmr-study>)
set_tests_properties(ddmr_study_end_to_end PROPERTIES LABELS tool TIMEOUT 120)
# The benchmark report's lead verdict on made-up runs (the benchmark itself is label bench).
add_test(NAME bench_report_verdict COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_bench_report.py)
set_tests_properties(bench_report_verdict PROPERTIES LABELS tool TIMEOUT 60)
add_test(NAME bench_timer_floor_output
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_timer_floor.sh $<TARGET_FILE:bench_timer_floor>)
set_tests_properties(bench_timer_floor_output PROPERTIES LABELS tool TIMEOUT 60)

# The DDS layer in one process (label dds): two participants on a per-PID domain.
add_executable(test_dds_layer dds/test_dds_layer.cpp)
target_link_libraries(test_dds_layer PRIVATE ddmr_dds ddmr_app GTest::gtest_main)
target_compile_definitions(test_dds_layer PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_dds_layer PRIVATE ${PROJECT_SOURCE_DIR}/netem)  # netem/stats_publisher.hpp
gtest_discover_tests(test_dds_layer NO_PRETTY_VALUES PROPERTIES LABELS dds TIMEOUT 60 DISCOVERY_TIMEOUT 30)
# What a DDS write allocates on the writing thread (a counting global operator new).
add_executable(test_dds_write_allocations dds/test_dds_write_allocations.cpp)
target_link_libraries(test_dds_write_allocations PRIVATE ddmr_dds ddmr_app GTest::gtest_main)
target_compile_definitions(test_dds_write_allocations PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(test_dds_write_allocations PROPERTIES ENABLE_EXPORTS ON)
gtest_discover_tests(test_dds_write_allocations NO_PRETTY_VALUES PROPERTIES LABELS dds TIMEOUT 60 DISCOVERY_TIMEOUT 30)

# The syscall() that answers Fast DDS's thread-id queries from a cache (label dds).
add_executable(test_thread_id_cache dds/test_thread_id_cache.cpp)
target_link_libraries(test_thread_id_cache PRIVATE ddmr_dds GTest::gtest_main)
gtest_discover_tests(test_thread_id_cache NO_PRETTY_VALUES PROPERTIES LABELS dds TIMEOUT 60 DISCOVERY_TIMEOUT 30)

# The nodes' real-time helpers in one process (label app): tests/app/.
add_executable(test_realtime_loop app/test_realtime_loop.cpp)
target_link_libraries(test_realtime_loop PRIVATE ddmr_app GTest::gtest_main)
gtest_discover_tests(test_realtime_loop NO_PRETTY_VALUES PROPERTIES LABELS app TIMEOUT 60 DISCOVERY_TIMEOUT 30)

# The three processes together (label integration): tests/integration/.
add_subdirectory(integration)
add_subdirectory(inject)
add_subdirectory(intruder)
# The compose demo on a Docker engine (label engine), run alone: tests/engine/.
add_subdirectory(engine)
# The docs' links and the README's executables (label docs): tests/docs/.
add_subdirectory(docs)

# The whole benchmark (bench/run.sh), quick, outside the default test run (label bench: deploy/run-tests.sh
# runs -LE 'engine|bench'). Run it alone: ctest -L bench. Its results stay in the build
# folder (docs/performance.md is rewritten only by bench/run.sh without --no-docs); it fails
# only when a measurement cannot run: speed targets are reported, not asserted.
add_test(NAME bench_run_quick
         COMMAND bash ${PROJECT_SOURCE_DIR}/bench/run.sh --quick --no-docs --out ${CMAKE_BINARY_DIR}/bench-out)
set_tests_properties(bench_run_quick PROPERTIES LABELS bench TIMEOUT 900 RUN_SERIAL TRUE
                     ENVIRONMENT DDMR_BUILD_DIR=${CMAKE_BINARY_DIR})
