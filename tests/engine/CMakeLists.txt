# The compose demo on a Docker engine (label engine), not integration, because
# deploy/run-tests.sh runs it alone after everything else (ctest -LE engine, then -L engine):
# its docker build takes both cores for minutes. Cold (no image cached) it builds the base
# image and the image; its own steps time out before this TIMEOUT, so that it always
# stops the engine it started. Skipped (77) where no engine can run. It shares
# tests/integration/common.sh and the domain-id numbering there (61 is its own).
find_program(DDMR_BASH bash REQUIRED)
add_test(NAME engine_compose
         COMMAND ${DDMR_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_engine.sh ${PROJECT_BINARY_DIR} 61)
set_tests_properties(engine_compose PROPERTIES LABELS engine TIMEOUT 2400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
