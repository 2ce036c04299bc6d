# ddmr-intruder: a test tool that forges commands and headings on a running run, with or
# without credentials (tests/integration/test_security_*.sh). Built with the nodes' layers.
add_executable(ddmr-intruder main.cpp)
target_link_libraries(ddmr-intruder PRIVATE ddmr_app ddmr_dds CLI11::CLI11)
