# `import dualpose` (docs/python.md): the pybind11 extension dualpose._dualpose over the core and the
# client libraries, with its package (__init__.py, the .pyi stub), laid out in build/python/dualpose
# so that PYTHONPATH=build/python finds it; `cmake --install` copies the package into
# DUALPOSE_PYTHON_INSTALL_DIR (default: the interpreter's site-packages).
#
# The interpreter is the first of `python3` on PATH and Debian's /usr/bin/python3 that imports numpy
# (a pyenv or venv python3 without numpy would otherwise be picked); -DPython3_EXECUTABLE=... chooses.
if(NOT Python3_EXECUTABLE)
  find_program(DUALPOSE_PATH_PYTHON3 NAMES python3 NO_CACHE)
  foreach(candidate IN ITEMS ${DUALPOSE_PATH_PYTHON3} /usr/bin/python3)
    execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE has_numpy OUTPUT_QUIET ERROR_QUIET)
    if(has_numpy EQUAL 0)
      set(Python3_EXECUTABLE ${candidate})
      break()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(WARNING "dualpose: no Python module (needs python3-dev, python3-numpy, pybind11-dev: bash tools/setup.sh)")
  set(DUALPOSE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
set(DUALPOSE_PYTHON_MODULE ON PARENT_SCOPE)
set(DUALPOSE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

set(package_dir ${PROJECT_BINARY_DIR}/python/dualpose)
file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(dualpose_python MODULE ${module_sources})
dualpose_compile_in_batches(dualpose_python)
target_include_directories(dualpose_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dualpose_python PRIVATE dualpose::integrate dualpose::json dualpose::dds)
target_compile_definitions(dualpose_python PRIVATE DUALPOSE_VERSION="${PROJECT_VERSION}")
dualpose_set_warnings(dualpose_python)
set_target_properties(dualpose_python PROPERTIES OUTPUT_NAME _dualpose LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# The static libraries linked into the shared module must be position-independent.
set_target_properties(dualpose_integrate dualpose_json dualpose_dds dualpose_idl_dds
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The pure-Python part of the package, copied beside the extension at build time.
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dualpose/*)
foreach(file IN LISTS package_files)
  get_filename_component(name ${file} NAME)
  add_custom_command(TARGET dualpose_python POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${package_dir}/${name})
endforeach()
# Rebuild (re-copy) when a package file changes.
set_property(TARGET dualpose_python APPEND PROPERTY LINK_DEPENDS ${package_files})

# The interpreter's platlib: where a local install goes and is imported from (on Debian
# /usr/local/lib/python3.X/dist-packages; Python3_SITEARCH would be the distribution's own folder).
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
set(DUALPOSE_PYTHON_INSTALL_DIR ${platlib} CACHE PATH "Where cmake --install puts the dualpose package")
install(TARGETS dualpose_python LIBRARY DESTINATION ${DUALPOSE_PYTHON_INSTALL_DIR}/dualpose)
install(FILES ${package_files} DESTINATION ${DUALPOSE_PYTHON_INSTALL_DIR}/dualpose)
