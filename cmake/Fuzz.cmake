# DUALPOSE_BUILD_FUZZ: the libFuzzer build (tests/fuzz, tools/fuzz.sh). Needs clang; instruments
# every target of the tree for coverage and runs it under ASan and UBSan (any UB aborts), so that
# the code the harnesses reach is the code the fuzzer sees. Kept to its own build directory
# (build-fuzz); the normal (gcc) build never sees these flags.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DUALPOSE_BUILD_FUZZ needs clang (libFuzzer): configure a separate build directory with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++, or run bash tools/fuzz.sh")
endif()
# Without clang's stack-depth coverage (on by default on Linux): the depth it measures moves with
# where the stack starts (ASan aligns its frames to 32 bytes; ASLR, and without it the size of the
# environment, move the start by 16), so it made two runs from one seed take different inputs
# (tools/fuzz.sh --ci).
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-coverage=stack-depth
                    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
