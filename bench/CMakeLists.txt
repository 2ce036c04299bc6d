add_executable(bench_sim_speed sim_speed.cpp)
target_link_libraries(bench_sim_speed PRIVATE ddmr_core fmt::fmt)
target_compile_definitions(bench_sim_speed PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Stand-in for N robots and operators, for bench/netem_robots.sh.
add_executable(bench_netem_load netem_load.cpp)
target_link_libraries(bench_netem_load PRIVATE ddmr_app ddmr_dds CLI11::CLI11)

# One DDS hop between two processes, raw Fast DDS and through common/dds (bench/run.sh).
add_executable(bench_dds_probe dds_probe.cpp)
target_link_libraries(bench_dds_probe PRIVATE ddmr_dds CLI11::CLI11 fmt::fmt)

# The whole benchmark, quick, outside the default test run (label bench: deploy/run-tests.sh
# runs -LE 'engine|bench'). Run it alone: ctest -L bench. Its results stay in the build
# folder (docs/performance.md is rewritten only by bench/run.sh without --no-docs); it fails
# only when a measurement cannot run: speed targets are reported, not asserted.
add_test(NAME bench_run_quick
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh --quick --no-docs --out ${CMAKE_BINARY_DIR}/bench-out)
set_tests_properties(bench_run_quick PROPERTIES LABELS bench TIMEOUT 900 RUN_SERIAL TRUE
                     ENVIRONMENT DDMR_BUILD_DIR=${CMAKE_BINARY_DIR})
