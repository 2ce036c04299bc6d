# The docs stand on their own (label docs): every relative link and image of README.md and
# docs/*.md resolves, and every executable a README code block names answers --help
# (docs_links, so it needs the executables built); and the checker itself reports each
# kind of breakage on a repository it makes (docs_checker_reports_each_breakage).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs_links
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME docs_checker_reports_each_breakage
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_check_docs.sh ${Python3_EXECUTABLE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py)
set_tests_properties(docs_links docs_checker_reports_each_breakage PROPERTIES LABELS docs TIMEOUT 60)
