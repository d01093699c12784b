# DUALPOSE_BUILD_FUZZ: the libFuzzer build (tests/fuzz, tools/fuzz.sh). Needs clang; instruments
# every target of the tree for coverage and runs it under ASan and UBSan (any UB aborts), so that
# the code the harnesses reach is the code the fuzzer sees. Kept to its own build directory
# (build-fuzz); the normal (gcc) build never sees these flags.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DUALPOSE_BUILD_FUZZ needs clang (libFuzzer): configure a separate build directory with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++, or run bash tools/fuzz.sh")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
