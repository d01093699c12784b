# The ROS 2 Humble message types dualpose speaks (README.md here), IDL -> idlc (C backend) ->
# static library dualpose::idl_ros2. Compiled once, like dualpose::idl_dds (idl/dds.cmake).
# NO_TYPE_INFO: a ROS 2 Humble node (rmw_cyclonedds, rmw_fastrtps) announces no XTypes type
# information, so neither do these types: endpoints match on the type name alone, as ROS 2's do.
set(DUALPOSE_ROS2_IDL builtin_interfaces std_msgs geometry_msgs nav_msgs tf2_msgs)
set(_idl "")
set(_c "")
foreach(_name ${DUALPOSE_ROS2_IDL})
  list(APPEND _idl ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.idl)
  list(APPEND _c ${CMAKE_CURRENT_BINARY_DIR}/${_name}.c)
endforeach()
idlc_generate(TARGET dualpose_idl_ros2_gen FILES ${_idl} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} NO_TYPE_INFO)

add_library(dualpose_idl_ros2 STATIC ${_c})
add_library(dualpose::idl_ros2 ALIAS dualpose_idl_ros2)
add_dependencies(dualpose_idl_ros2 dualpose_idl_ros2_gen_generate)
target_include_directories(dualpose_idl_ros2 SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dualpose_idl_ros2 PUBLIC CycloneDDS::ddsc)
# The ROS 2 .msg definitions (msg/), for the tests' independent serializer and ros2msg schemas.
set(DUALPOSE_ROS2_MSG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/msg CACHE INTERNAL "ROS 2 .msg definitions")
