# dualpose_compile_in_batches(target [SIZE n] [SKIP file...]): with DUALPOSE_UNITY (on by default),
# the target's files compile in batches of n (default 8; a unity build), so that the heavy headers
# they share (Eigen, GoogleTest, CLI11, nlohmann::json, spdlog, pybind11, Boost.Beast) are parsed once
# a batch rather than once a file: about a fifth of a clean build's CPU, which CI's 20 minutes on 2
# cores need. Every library of client/ and service/ is built so, and the test binaries and the
# Python module whose files share the most; their files keep file-local names distinct. SKIP keeps
# files out of the batches (generated tables with clashing local names, a file that replaces
# operator new, explicit specializations a batch would instantiate first). tools/tidy.sh checks a
# batch for its files.
function(dualpose_compile_in_batches target)
  cmake_parse_arguments(arg "" "SIZE" "SKIP" ${ARGN})
  if(NOT DUALPOSE_UNITY)
    return()
  endif()
  if(NOT arg_SIZE)
    set(arg_SIZE 8)
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${arg_SIZE})
  if(arg_SKIP)
    set_source_files_properties(${arg_SKIP} TARGET_DIRECTORY ${target} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endfunction()
