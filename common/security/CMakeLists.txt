# Checks of a participant's DDS-Security credential files (OpenSSL, as Fast DDS's
# builtin plugins use it, and tinyxml2, the parser of Fast DDS's Access-Permissions).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(tinyxml2 REQUIRED)
add_library(ddmr_security STATIC credentials.cpp)
target_include_directories(ddmr_security PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_security PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2)
