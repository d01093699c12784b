# Checks of the source tree itself (label lint): every C/C++ file formatted (tools/format.sh
# --check), the layering and naming rules (tools/check_tree.py, and its self-test: each rule
# catches a planted violation). They read the sources only.
find_program(BASH_EXECUTABLE bash REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lint.format COMMAND ${BASH_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/format.sh --check)
add_test(NAME lint.tree COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_tree.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME lint.tree_self_test COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_tree.py --self-test)
set_tests_properties(lint.format lint.tree lint.tree_self_test PROPERTIES LABELS lint TIMEOUT 120)
