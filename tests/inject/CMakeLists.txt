# ddmr-inject: a test tool that writes broken samples onto the consumer topics of a running
# real-time run (tests/integration/test_malicious_samples.sh). Built with the nodes' layers.
add_executable(ddmr-inject main.cpp)
target_link_libraries(ddmr-inject PRIVATE ddmr_app ddmr_dds CLI11::CLI11)
