# Several hosts (issue 10, item 2): each test makes its own namespaces h1..h3 joined through a
# bridge namespace (tools/hosts.sh run; no uplink, gone with the test) and runs on h1 beside
# dualposed, with deploy/cyclonedds-lan.xml on every host (label hosts). No root needed: a normal
# user's hosts are made inside a user namespace; where the kernel refuses one, hosts.sh exits 77
# and the test shows as skipped, with the reason:
#   bash tools/netns.sh ctest --test-dir build -L hosts --output-on-failure
if(NOT TARGET dualposed OR NOT TARGET dualpose)
  return()
endif()
dualpose_add_process_tests(dualpose_hosts_tests hosts_test.cpp)
target_link_libraries(dualpose_hosts_tests PRIVATE dualpose_recovery_support)

# One ctest test per TEST_F of the source, each inside namespaces of its own.
file(STRINGS hosts_test.cpp DUALPOSE_HOSTS_TESTS REGEX "^TEST_F\\(Hosts, [A-Za-z0-9_]+\\)")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS hosts_test.cpp)
foreach(line IN LISTS DUALPOSE_HOSTS_TESTS)
  string(REGEX REPLACE "^TEST_F\\(Hosts, ([A-Za-z0-9_]+)\\).*" "\\1" name "${line}")
  add_test(NAME Hosts.${name}
    COMMAND bash ${PROJECT_SOURCE_DIR}/tools/hosts.sh run --hosts 3 --on h1 --
            $<TARGET_FILE:dualpose_hosts_tests> --gtest_filter=Hosts.${name})
  set_tests_properties(Hosts.${name} PROPERTIES LABELS hosts TIMEOUT 180 SKIP_RETURN_CODE 77)
  # Three shards, a sender at 12 000 twists/s and the subscriber fill both cores: run alone, so
  # that no other test's load stretches a shard's stall past the liveliness lease.
  if(name MATCHES "Shards")
    set_tests_properties(Hosts.${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()
