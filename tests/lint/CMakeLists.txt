# Checks of the source tree itself (label lint): every C/C++ file formatted (tools/format.sh
# --check), the layering and naming rules (tools/check_tree.py, and its self-test: each rule
# catches a planted violation). They read the sources only.
find_program(BASH_EXECUTABLE bash REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lint.format COMMAND ${BASH_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/format.sh --check)
add_test(NAME lint.tree COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_tree.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME lint.tree_self_test COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_tree.py --self-test)
# tools/test.sh's summary of a ctest run (skips and their reasons) on planted results.
add_test(NAME lint.test_summary_self_test COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/test_summary.py --self-test)
set_tests_properties(lint.format lint.tree lint.tree_self_test lint.test_summary_self_test PROPERTIES LABELS lint TIMEOUT 120)

# clang-tidy with .clang-tidy's checks over the product code (client/ and service/; the core's
# headers through the files that include them): the short form CI runs, about two minutes on two
# cores. The whole tree, tests and benchmarks too: bash tools/tidy.sh (about four times as long).
add_test(NAME lint.tidy COMMAND ${BASH_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/tidy.sh -p ${PROJECT_BINARY_DIR} -j 2
                                "^(client|service)/")
set_tests_properties(lint.tidy PROPERTIES LABELS "lint;tidy" PROCESSORS 2 TIMEOUT 1800)
