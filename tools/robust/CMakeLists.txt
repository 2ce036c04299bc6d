# ddmr-robust: robust stability against model error (core::linearise_loop) on the command line.
add_executable(ddmr-robust main.cpp)
target_link_libraries(ddmr-robust PRIVATE ddmr_core ddmr_app CLI11::CLI11)
