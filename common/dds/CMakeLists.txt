# The DDS layer: participant and QoS set-up, topic names, typed writers and readers.
# With the nodes, the only code that includes Fast DDS; it hands the core plain types.
set(DDMR_DDS_PROFILES_DEFAULT "${PROJECT_SOURCE_DIR}/deploy/dds/profiles.xml"
    CACHE FILEPATH "Fast DDS XML profiles used when neither --dds-profiles nor DDMR_DDS_PROFILES is given")

add_library(ddmr_dds STATIC config.cpp participant.cpp security.cpp)
target_include_directories(ddmr_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_dds PUBLIC ddmr_idl ddmr_core fastrtps PRIVATE ddmr_security fmt::fmt)
target_compile_definitions(ddmr_dds PRIVATE DDMR_DDS_PROFILES_DEFAULT="${DDMR_DDS_PROFILES_DEFAULT}")
