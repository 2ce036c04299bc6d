add_executable(bench_sim_speed sim_speed.cpp)
target_link_libraries(bench_sim_speed PRIVATE ddmr_core fmt::fmt)
target_compile_definitions(bench_sim_speed PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Stand-in for N robots and operators, for bench/netem_robots.sh.
add_executable(bench_netem_load netem_load.cpp)
target_link_libraries(bench_netem_load PRIVATE ddmr_app ddmr_dds CLI11::CLI11)

# One DDS hop between two processes, raw Fast DDS and through common/dds (bench/run.sh).
add_executable(bench_dds_probe dds_probe.cpp)
target_link_libraries(bench_dds_probe PRIVATE ddmr_dds CLI11::CLI11 fmt::fmt)


# The host's timer floor with timestamps, run beside the main job (bench/run.sh).
add_executable(bench_timer_floor timer_floor.cpp)
target_link_libraries(bench_timer_floor PRIVATE ddmr_app CLI11::CLI11 fmt::fmt)
