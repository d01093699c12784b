# Checks of the repository itself (label repo): it stands alone (no file refers outside it), every
# reference-vector file is read by a test, and docs/protocol.md shows the wire types of idl/. They
# read the source tree only, and need bash.
find_program(BASH_EXECUTABLE bash REQUIRED)
add_test(NAME repo.standalone
         COMMAND ${BASH_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_no_outside_refs.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo.vectors_used
         COMMAND ${BASH_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_vectors_used.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo.protocol_types
         COMMAND ${BASH_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_protocol_types.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(repo.standalone repo.vectors_used repo.protocol_types PROPERTIES LABELS repo TIMEOUT 60)
