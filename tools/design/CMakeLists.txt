# The design synthesis search: pure core logic (common/core/design/synthesis.cpp, on the
# math of ddmr_design only). Defined here so that this change stays within tools/design;
# its natural home is next to ddmr_design in common/core/CMakeLists.txt.
ddmr_core_library(ddmr_synthesis ${PROJECT_SOURCE_DIR}/common/core/design/synthesis.cpp)
target_link_libraries(ddmr_synthesis PUBLIC ddmr_design)

add_executable(ddmr-design main.cpp loop_delay.cpp)
target_link_libraries(ddmr-design PRIVATE ddmr_synthesis ddmr_core ddmr_app CLI11::CLI11)
