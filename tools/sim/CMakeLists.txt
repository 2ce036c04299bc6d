add_executable(ddmr-sim main.cpp sweep.cpp)
target_link_libraries(ddmr-sim PRIVATE ddmr_core ddmr_app CLI11::CLI11 fmt::fmt)
