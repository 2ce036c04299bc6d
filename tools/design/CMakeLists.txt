# ddmr-design: the design synthesis search (common/core/design/synthesis) on the command line.
add_executable(ddmr-design main.cpp loop_delay.cpp)
target_link_libraries(ddmr-design PRIVATE ddmr_synthesis ddmr_core ddmr_app CLI11::CLI11)
