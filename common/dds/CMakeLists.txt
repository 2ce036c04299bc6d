# The DDS layer: participant and QoS set-up, topic names, typed writers and readers.
# With the nodes, the only code that includes Fast DDS; it hands the core plain types.
set(DDMR_DDS_PROFILES_DEFAULT "${PROJECT_SOURCE_DIR}/deploy/dds/profiles.xml"
    CACHE FILEPATH "Fast DDS XML profiles used when neither --dds-profiles nor DDMR_DDS_PROFILES is given")

add_library(ddmr_dds STATIC config.cpp participant.cpp security.cpp)
target_include_directories(ddmr_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ddmr_dds PUBLIC ddmr_idl ddmr_core fastrtps PRIVATE ddmr_security fmt::fmt)
target_compile_definitions(ddmr_dds PRIVATE DDMR_DDS_PROFILES_DEFAULT="${DDMR_DDS_PROFILES_DEFAULT}")
# Compiled into each program that links ddmr_dds, as its own object (an archive member
# would never be linked: nothing of the program calls it). Why: thread_id_cache.hpp.
target_sources(ddmr_dds INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/thread_id_cache.cpp)
target_link_libraries(ddmr_dds INTERFACE ${CMAKE_DL_LIBS})
