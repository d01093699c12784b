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
# headers through the files that include them): the short form CI runs, about four minutes of CPU.
# The whole tree, tests and benchmarks too: bash tools/tidy.sh (about four times as long).
# It runs in the idle scheduling class beside the other tests (which mostly wait on processes and
# the network), started first (its COST): it takes the CPU they leave and never competes with them.
add_test(NAME lint.tidy COMMAND ${BASH_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/tidy.sh -p ${PROJECT_BINARY_DIR} -j 2
                                --idle "^(client|service)/")
set_tests_properties(lint.tidy PROPERTIES LABELS "lint;tidy" COST 10000 TIMEOUT 1800)

# The core promises C++17 (the rest of the project builds as C++20): every header of
# include/dualpose compiles alone, as C++17, included twice (its include guard), preconditions
# compiled in, each in a generated source of its own that includes only it, so a header that uses
# a C++20 construct or leans on another header's includes fails the build. The test builds the
# target again: after a header changed, ctest alone catches it too.
file(GLOB_RECURSE DUALPOSE_CORE_HEADERS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/dualpose/*.hpp)
set(DUALPOSE_CORE_HEADER_SOURCES)
foreach(header IN LISTS DUALPOSE_CORE_HEADERS)
  string(MAKE_C_IDENTIFIER ${header} name)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/core_headers_cxx17/${name}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n#include \"${header}\"\n" @ONLY)
  list(APPEND DUALPOSE_CORE_HEADER_SOURCES ${source})
endforeach()
add_library(dualpose_core_headers_cxx17 OBJECT ${DUALPOSE_CORE_HEADER_SOURCES})
target_link_libraries(dualpose_core_headers_cxx17 PRIVATE dualpose::core)
set_target_properties(dualpose_core_headers_cxx17 PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                                             CXX_EXTENSIONS OFF)
# -pedantic-errors: what GCC and Clang accept from C++20 in C++17 mode as an extension (designated
# initializers and the like) is an error too.
target_compile_options(dualpose_core_headers_cxx17 PRIVATE -UNDEBUG -pedantic-errors)
dualpose_set_warnings(dualpose_core_headers_cxx17)
add_test(NAME lint.core_headers_cxx17
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target dualpose_core_headers_cxx17)
set_tests_properties(lint.core_headers_cxx17 PROPERTIES LABELS lint TIMEOUT 600)
