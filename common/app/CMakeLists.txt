# Command line, scenario resolution, signals and error phases shared by the nodes.
find_package(spdlog REQUIRED)
# The end-of-run reports as JSON (summary_json.hpp); brings nlohmann to whoever links it.
add_library(ddmr_report STATIC summary_json.cpp)
target_include_directories(ddmr_report PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_report PUBLIC ddmr_nodes nlohmann_json::nlohmann_json)

add_library(ddmr_app STATIC node_app.cpp clock_driver.cpp realtime.cpp)
target_include_directories(ddmr_app PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_app PUBLIC ddmr_core ddmr_report spdlog::spdlog PRIVATE CLI11::CLI11)
