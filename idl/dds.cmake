# dualpose.idl -> idlc (C backend) -> static library dualpose::idl_dds.
# idlc_generate() makes an INTERFACE library whose generated .c is compiled into every target that
# links it; linked from both dualpose_dds and the executables that would define the type
# descriptors twice. So the generated sources are compiled once, here, into a static library.
find_package(CycloneDDS 0.10 REQUIRED)

idlc_generate(TARGET dualpose_idl_dds_gen FILES ${CMAKE_CURRENT_LIST_DIR}/dualpose.idl WARNINGS no-implicit-extensibility)

add_library(dualpose_idl_dds STATIC ${CMAKE_CURRENT_BINARY_DIR}/dualpose.c)
add_library(dualpose::idl_dds ALIAS dualpose_idl_dds)
add_dependencies(dualpose_idl_dds dualpose_idl_dds_gen_generate)
# Generated code: SYSTEM so that its style is not held to our warning flags.
target_include_directories(dualpose_idl_dds SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dualpose_idl_dds PUBLIC CycloneDDS::ddsc)
