# The Foxglove WebSocket server and the web view of dualposed (server.hpp). Boost.Beast
# and Boost.Asio are header-only: they are compiled in server.cpp alone.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# Compiled into the binary: the page and what it imports (served under /), and the schemas.
set(DUALPOSE_FOXGLOVE_FILES
  web/index.html web/view.js web/protocol.js
  web/vendor/three/three.module.min.js web/vendor/three/three.core.min.js web/vendor/three/OrbitControls.js
  web/vendor/three/LICENSE
  schemas/FrameTransforms.json)
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/foxglove_assets_data.cpp)
list(TRANSFORM DUALPOSE_FOXGLOVE_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE asset_paths)
string(REPLACE ";" "|" asset_list "${DUALPOSE_FOXGLOVE_FILES}")
add_custom_command(OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${assets_cpp} -DFILES=${asset_list}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${asset_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the web view and the Foxglove schemas"
  VERBATIM)

# The ROS 2 message definitions (idl/ros2/msg/<pkg>/msg/<Name>.msg): the schemas of the CDR channels.
set(msg_dir ${PROJECT_SOURCE_DIR}/idl/ros2/msg)
file(GLOB_RECURSE DUALPOSE_ROS2_MSG_FILES RELATIVE ${msg_dir} CONFIGURE_DEPENDS ${msg_dir}/*.msg)
set(msgs_cpp ${CMAKE_CURRENT_BINARY_DIR}/ros2_msg_files_data.cpp)
list(TRANSFORM DUALPOSE_ROS2_MSG_FILES PREPEND ${msg_dir}/ OUTPUT_VARIABLE msg_paths)
string(REPLACE ";" "|" msg_list "${DUALPOSE_ROS2_MSG_FILES}")
add_custom_command(OUTPUT ${msgs_cpp}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${msg_dir} -DOUT=${msgs_cpp} -DFILES=${msg_list} -DFUNCTION=ros2_msg_files
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${msg_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the ROS 2 message definitions"
  VERBATIM)

dualposed_library(foxglove DEPENDS pipeline
  SOURCES ${assets_cpp} ${msgs_cpp}
  LIBS dualpose::dds dualpose::json spdlog::spdlog Threads::Threads
  PRIVATE_LIBS Boost::headers nlohmann_json::nlohmann_json)
# The two generated tables name their arrays alike (embed_assets.cmake): kept out of the batches.
dualpose_compile_in_batches(dualposed_foxglove SKIP ${assets_cpp} ${msgs_cpp})
