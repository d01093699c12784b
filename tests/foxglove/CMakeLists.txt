# Foxglove WebSocket server and web view (issue 11), tested with the real third-party clients:
# @foxglove/ws-protocol (a user's Foxglove), ajv (the advertised JSON Schemas) and Debian's
# Chromium driven by playwright-core (the page). Node packages: package.json / package-lock.json
# here, installed by tools/setup.sh (`npm ci`). Inside the loopback-only namespace:
#   bash tools/netns.sh ctest --test-dir build -L foxglove --output-on-failure
find_program(NODE_EXECUTABLE node)
set(foxglove_env
  DUALPOSED_PATH=$<TARGET_FILE:dualposed> DUALPOSE_CLI_PATH=$<TARGET_FILE:dualpose>
  DUALPOSE_SOURCE_DIR=${PROJECT_SOURCE_DIR} DUALPOSE_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR})
foreach(name channels slow_client bad_input page ros2_cdr)
  if(NOT NODE_EXECUTABLE OR NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
    # Not skipped silently: the test fails and says what is missing.
    add_test(NAME foxglove.${name} COMMAND ${CMAKE_COMMAND} -E echo
      "node or tests/foxglove/node_modules missing: run bash tools/setup.sh (npm ci in tests/foxglove)")
    set_tests_properties(foxglove.${name} PROPERTIES WILL_FAIL ON)
  else()
    # run_file.mjs: node's test runner, exiting 77 when every test of the file skipped (outside
    # tools/netns.sh), so that ctest shows it as skipped, not passed.
    add_test(NAME foxglove.${name}
      COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_file.mjs ${CMAKE_CURRENT_SOURCE_DIR}/${name}.test.mjs)
  endif()
  set_tests_properties(foxglove.${name} PROPERTIES LABELS "foxglove;network" TIMEOUT 240
    ENVIRONMENT "${foxglove_env}" SKIP_RETURN_CODE 77)
endforeach()
# Chromium takes both cores for a while: the page test gets them to itself (it timed out beside
# other tests under ctest -j2).
set_tests_properties(foxglove.page PROPERTIES PROCESSORS 2)
