add_executable(ddmr-netem main.cpp serve.cpp)
target_link_libraries(ddmr-netem PRIVATE ddmr_app ddmr_dds CLI11::CLI11)
