# The wire types: fastddsgen turns ddmr.idl into C++ at build time (never committed).
# fastddsgen 2.3 writes four files for one IDL: <name>.h/.cxx (the types and their CDR
# serialization) and <name>PubSubTypes.h/.cxx (the TopicDataType glue Fast DDS needs).
set(DDMR_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/ddmr.idl)
set(DDMR_IDL_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(DDMR_IDL_GENERATED_SOURCES
  ${DDMR_IDL_GENERATED_DIR}/ddmr.cxx
  ${DDMR_IDL_GENERATED_DIR}/ddmrPubSubTypes.cxx)
set(DDMR_IDL_GENERATED_HEADERS
  ${DDMR_IDL_GENERATED_DIR}/ddmr.h
  ${DDMR_IDL_GENERATED_DIR}/ddmrPubSubTypes.h)

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

# fastddsgen fails unless its output folder exists, hence the make_directory first.
# -replace: overwrite the previous output, so an edited IDL regenerates cleanly.
add_custom_command(
  OUTPUT ${DDMR_IDL_GENERATED_SOURCES} ${DDMR_IDL_GENERATED_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DDMR_IDL_GENERATED_DIR}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${DDMR_IDL_GENERATED_DIR} ${DDMR_IDL_FILE}
  DEPENDS ${DDMR_IDL_FILE}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "fastddsgen: generating the ddmr IDL types"
  VERBATIM)

add_library(ddmr_idl STATIC ${DDMR_IDL_GENERATED_SOURCES} ${DDMR_IDL_GENERATED_HEADERS})
# Generated code is not ours to fix: drop the project-wide warning flags (and -Werror)
# that add_compile_options put on every target, and silence it instead.
set_target_properties(ddmr_idl PROPERTIES COMPILE_OPTIONS "-w")
# SYSTEM: consumers compiled with our warnings do not see warnings from these headers.
target_include_directories(ddmr_idl SYSTEM PUBLIC ${DDMR_IDL_GENERATED_DIR})
target_link_libraries(ddmr_idl PUBLIC fastrtps fastcdr)
