add_executable(bench_sim_speed sim_speed.cpp)
target_link_libraries(bench_sim_speed PRIVATE ddmr_core)
target_compile_definitions(bench_sim_speed PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
