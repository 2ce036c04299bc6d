# ddmr-study: Monte Carlo studies and sensitivity sweeps of the in-process loop.
find_package(Threads REQUIRED)
add_executable(ddmr-study main.cpp study.cpp)
target_link_libraries(ddmr-study PRIVATE ddmr_core ddmr_app CLI11::CLI11 fmt::fmt Threads::Threads)
target_compile_definitions(ddmr-study PRIVATE DDMR_PLOT_STUDY_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot_study.py")
