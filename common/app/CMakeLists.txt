# Command line, scenario resolution, signals and error phases shared by the nodes.
find_package(spdlog REQUIRED)
add_library(ddmr_app STATIC node_app.cpp clock_driver.cpp)
target_include_directories(ddmr_app PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_app PUBLIC ddmr_core spdlog::spdlog PRIVATE CLI11::CLI11)
