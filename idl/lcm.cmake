# LCM wire types (docs/protocol.md §LCM): idl/dualpose.lcm -> lcm-gen at build time.
#   C++:  header-only classes in ${DUALPOSE_LCM_GEN_DIR}/cpp/dualpose/*.hpp, INTERFACE target
#         dualpose::idl_lcm (include path + liblcm).
#   Java: classes compiled against lcm.jar into ${PROJECT_BINARY_DIR}/share/java/dualpose_lcm.jar
#         (target dualpose_lcm_jar, in ALL) so that `CLASSPATH=<jar>:lcm.jar lcm-spy` decodes every
#         channel.
# Nothing generated is committed; the list of types is read from the .lcm so that a new struct
# needs no edit here.

set(DUALPOSE_LCM_FILE ${CMAKE_CURRENT_SOURCE_DIR}/dualpose.lcm)
set(DUALPOSE_LCM_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcm_gen)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DUALPOSE_LCM_FILE})

find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
# lcm.pc requires glib's development files although nothing we compile includes glib, so the
# library is located directly rather than through pkg-config.
find_path(LCM_INCLUDE_DIR lcm/lcm.h REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
if(NOT TARGET lcm::lcm)
  add_library(lcm::lcm UNKNOWN IMPORTED)
  set_target_properties(lcm::lcm PROPERTIES IMPORTED_LOCATION ${LCM_LIBRARY}
                                            INTERFACE_INCLUDE_DIRECTORIES ${LCM_INCLUDE_DIR})
endif()

file(STRINGS ${DUALPOSE_LCM_FILE} _dualpose_lcm_structs REGEX "^[ \t]*struct[ \t]+[A-Za-z0-9_]+")
set(DUALPOSE_LCM_TYPES "")
foreach(_line IN LISTS _dualpose_lcm_structs)
  string(REGEX REPLACE "^[ \t]*struct[ \t]+([A-Za-z0-9_]+).*" "\\1" _name "${_line}")
  list(APPEND DUALPOSE_LCM_TYPES ${_name})
endforeach()
if(NOT DUALPOSE_LCM_TYPES)
  message(FATAL_ERROR "idl/lcm.cmake: no struct found in ${DUALPOSE_LCM_FILE}")
endif()
set(DUALPOSE_LCM_TYPES ${DUALPOSE_LCM_TYPES} CACHE INTERNAL "LCM type names of dualpose.lcm")

set(_hpp "")
set(_java "")
foreach(_t IN LISTS DUALPOSE_LCM_TYPES)
  list(APPEND _hpp ${DUALPOSE_LCM_GEN_DIR}/cpp/dualpose/${_t}.hpp)
  list(APPEND _java ${DUALPOSE_LCM_GEN_DIR}/java/dualpose/${_t}.java)
endforeach()

# The output folders are wiped first so that a struct removed from the .lcm leaves no stale class.
add_custom_command(OUTPUT ${_hpp}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${DUALPOSE_LCM_GEN_DIR}/cpp
  COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-std c++11 --cpp-hpath ${DUALPOSE_LCM_GEN_DIR}/cpp ${DUALPOSE_LCM_FILE}
  DEPENDS ${DUALPOSE_LCM_FILE}
  COMMENT "lcm-gen (C++): dualpose.lcm" VERBATIM)
add_custom_command(OUTPUT ${_java}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${DUALPOSE_LCM_GEN_DIR}/java
  COMMAND ${LCM_GEN_EXECUTABLE} --java --jpath ${DUALPOSE_LCM_GEN_DIR}/java ${DUALPOSE_LCM_FILE}
  DEPENDS ${DUALPOSE_LCM_FILE}
  COMMENT "lcm-gen (Java): dualpose.lcm" VERBATIM)

# An INTERFACE library with the generated headers as sources gets a build rule, and everything that
# links it is ordered after the generation.
add_library(dualpose_idl_lcm INTERFACE ${_hpp})
add_library(dualpose::idl_lcm ALIAS dualpose_idl_lcm)
# SYSTEM: the generated code is not ours to keep -Wpedantic clean (C casts, LL hash literals).
target_include_directories(dualpose_idl_lcm SYSTEM INTERFACE ${DUALPOSE_LCM_GEN_DIR}/cpp)
target_link_libraries(dualpose_idl_lcm INTERFACE lcm::lcm)

# ---- Java classes and the jar lcm-spy loads ----
find_package(Java 1.8 REQUIRED COMPONENTS Development Runtime)
include(UseJava)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java REQUIRED)
set(DUALPOSE_LCM_JAR_DIR ${PROJECT_BINARY_DIR}/share/java)
add_jar(dualpose_lcm_jar
  SOURCES ${_java}
  INCLUDE_JARS ${LCM_JAR}
  OUTPUT_NAME dualpose_lcm
  OUTPUT_DIR ${DUALPOSE_LCM_JAR_DIR})
set(DUALPOSE_LCM_JAR ${DUALPOSE_LCM_JAR_DIR}/dualpose_lcm.jar CACHE INTERNAL "The built jar of the LCM Java classes")
install_jar(dualpose_lcm_jar DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
# What lcm-spy needs on its classpath: our jar, liblcm's, and jchart2d (lcm-spy's plotting
# dependency, Debian libjchart2d-java; without it lcm-spy does not start). tools/lcm-spy.sh uses it.
find_file(JCHART2D_JAR jchart2d.jar PATHS /usr/share/java /usr/local/share/java)
set(_spy_cp ${DUALPOSE_LCM_JAR} ${LCM_JAR})
if(JCHART2D_JAR)
  list(APPEND _spy_cp ${JCHART2D_JAR})
endif()
string(JOIN ":" _spy_cp ${_spy_cp})
set(DUALPOSE_LCM_SPY_CLASSPATH ${_spy_cp} CACHE INTERNAL "Classpath for lcm-spy with the dualpose types")
