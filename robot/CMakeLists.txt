add_executable(ddmr-robot main.cpp)
target_link_libraries(ddmr-robot PRIVATE ddmr_app ddmr_dds CLI11::CLI11)
