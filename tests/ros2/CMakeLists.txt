# The ROS 2 profile (docs/ros2.md), label ros2.
#   dualpose_ros2_tests: names, stamps, conversions, the CDR encoder, [ros2] config, seq numbering.
#   dualpose_ros2_wire_tests: dualposed --ros2 against a ROS 2 node made of idl/ros2/ and Cyclone's
#     C API only (ros_node.*), and the independent serializer @foxglove/rosmsg2-serialization (node/,
#     installed by tools/setup.sh with `npm ci`). Inside tools/netns.sh only (they skip elsewhere):
#       bash tools/netns.sh ctest --test-dir build -L ros2 --output-on-failure
add_executable(dualpose_ros2_tests unit_test.cpp)
target_link_libraries(dualpose_ros2_tests PRIVATE dualposed_app GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_ros2_tests PRIVATE DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dualpose_set_warnings(dualpose_ros2_tests)
gtest_discover_tests(dualpose_ros2_tests PROPERTIES LABELS ros2 DISCOVERY_TIMEOUT 60)

# "A ROS 2 node": the generated ROS types and libddsc, nothing of dualpose.
add_library(dualpose_ros2_test_node STATIC ros_node.cpp)
target_include_directories(dualpose_ros2_test_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_ros2_test_node PUBLIC dualpose::idl_ros2)
dualpose_set_warnings(dualpose_ros2_test_node)

find_program(DUALPOSE_NODE_EXECUTABLE node)
if(NOT DUALPOSE_NODE_EXECUTABLE)
  set(DUALPOSE_NODE_EXECUTABLE "")
endif()
add_executable(dualpose_ros2_wire_tests wire_test.cpp)
target_link_libraries(dualpose_ros2_wire_tests PRIVATE
  dualpose_test_harness dualpose_ros2_test_node dualposed_app dualpose::json GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_ros2_wire_tests PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>"
  DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DUALPOSE_NODE="${DUALPOSE_NODE_EXECUTABLE}"
  DUALPOSE_ROS2_JS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node" DUALPOSE_ROS2_MSG_DIR="${DUALPOSE_ROS2_MSG_DIR}")
add_dependencies(dualpose_ros2_wire_tests dualposed dualpose)
dualpose_set_warnings(dualpose_ros2_wire_tests)
gtest_discover_tests(dualpose_ros2_wire_tests PROPERTIES LABELS ros2 TIMEOUT 120 DISCOVERY_TIMEOUT 60)

# The sink in this process against the node (tf_odom_sink.hpp): stamps sent once, odometry writers
# made on the main loop only. Inside tools/netns.sh only (they skip elsewhere).
add_executable(dualpose_ros2_sink_tests sink_test.cpp)
target_link_libraries(dualpose_ros2_sink_tests PRIVATE
  dualpose_test_harness dualpose_ros2_test_node dualposed_ros2 GTest::gtest GTest::gtest_main)
dualpose_set_warnings(dualpose_ros2_sink_tests)
gtest_discover_tests(dualpose_ros2_sink_tests PROPERTIES LABELS ros2 TIMEOUT 120 DISCOVERY_TIMEOUT 60)
