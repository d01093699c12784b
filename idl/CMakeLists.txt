# Wire types, generated at build time; no generated file is committed.
include(${CMAKE_CURRENT_SOURCE_DIR}/dds.cmake)   # dualpose.idl -> idlc -> target dualpose::idl_dds
include(${CMAKE_CURRENT_SOURCE_DIR}/lcm.cmake)   # dualpose.lcm -> lcm-gen (C++, Java jar) -> dualpose::idl_lcm
add_subdirectory(ros2)                           # idl/ros2/*.idl -> idlc -> dualpose::idl_ros2 (ROS 2 profile)
