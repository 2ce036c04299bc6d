add_executable(ddmr-operator main.cpp recorder.cpp sample_tap.cpp run_summary.cpp)
target_link_libraries(ddmr-operator PRIVATE ddmr_app ddmr_dds CLI11::CLI11)
