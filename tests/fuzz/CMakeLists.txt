# Fuzz harnesses (docs/building-and-testing.md §Fuzzing): tests/fuzz/<name>_fuzz.cpp each defines LLVMFuzzerTestOneInput and
# has its corpus in corpus/<name>/ (seeds, minimized runs, and every crash input found).
#   - DUALPOSE_BUILD_FUZZ (clang, its own build directory): dualpose_<name>_fuzz, the libFuzzer
#     binary (bash tools/fuzz.sh builds and runs them).
#   - DUALPOSE_BUILD_TESTS (the normal build): dualpose_<name>_replay, the same harness over its
#     committed corpus, ctest fuzz_corpus.<name> (label fuzz): each crash once found stays a test.
if(DUALPOSE_BUILD_TESTS)  # the replays' main(), compiled once for all of them
  add_library(dualpose_fuzz_replay_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_link_libraries(dualpose_fuzz_replay_main PRIVATE dualpose::core)
  dualpose_set_warnings(dualpose_fuzz_replay_main)
endif()
function(dualpose_fuzz_harness name)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  if(DUALPOSE_BUILD_FUZZ)
    add_executable(dualpose_${name}_fuzz ${source})
    target_link_libraries(dualpose_${name}_fuzz PRIVATE ${ARGN})
    target_link_options(dualpose_${name}_fuzz PRIVATE -fsanitize=fuzzer)
    dualpose_set_warnings(dualpose_${name}_fuzz)
  endif()
  if(DUALPOSE_BUILD_TESTS)
    add_executable(dualpose_${name}_replay ${source})
    target_link_libraries(dualpose_${name}_replay PRIVATE dualpose_fuzz_replay_main ${ARGN})
    dualpose_set_warnings(dualpose_${name}_replay)
    add_test(NAME fuzz_corpus.${name}
             COMMAND dualpose_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus.${name} PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endfunction()

dualpose_fuzz_harness(twist_json dualpose::json)
dualpose_fuzz_harness(pose_json dualpose::json)
dualpose_fuzz_harness(integrator dualpose::core)
dualpose_fuzz_harness(mcap dualpose::mcap dualpose::core)
if(TARGET dualpose_lcm)
  dualpose_fuzz_harness(lcm_codec dualpose::lcm)
endif()
if(TARGET dualposed_config)
  dualpose_fuzz_harness(config dualposed_config)
endif()
