# The Python module's pytest suites (label python): one ctest test per file, run by run_pytest.py
# (exit 77 = SKIPPED when every test skipped, e.g. the live test outside tools/netns.sh). They use
# the module in build/python, the real dualpose and dualposed of build/bin and tests/data/vectors.
# By hand: bash tools/netns.sh ctest --test-dir build -L python --output-on-failure
set(suites forms tangent integrate live example)
if(NOT DUALPOSE_PYTHON_MODULE)
  find_program(DUALPOSE_SH sh REQUIRED)
  foreach(suite IN LISTS suites)
    add_test(NAME python.${suite} COMMAND ${DUALPOSE_SH} -c "echo 'no Python module in this build (pybind11-dev, python3-numpy: tools/setup.sh)'; exit 77")
    set_tests_properties(python.${suite} PROPERTIES LABELS python SKIP_RETURN_CODE 77)
  endforeach()
  return()
endif()
foreach(suite IN LISTS suites)
  add_test(NAME python.${suite}
           COMMAND ${DUALPOSE_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py -q
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${suite} PROPERTIES LABELS python SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;DUALPOSE_BIN_DIR=${PROJECT_BINARY_DIR}/bin;PYTHONDONTWRITEBYTECODE=1")
endforeach()
