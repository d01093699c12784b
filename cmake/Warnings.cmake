# Project-wide warning and sanitizer flags, applied to dualpose's own targets through
# dualpose_set_warnings(target).
add_library(dualpose_warnings INTERFACE)
target_compile_options(dualpose_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow>)
if(DUALPOSE_SANITIZE)
  target_compile_options(dualpose_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(dualpose_warnings INTERFACE -fsanitize=address,undefined)
endif()
function(dualpose_set_warnings target)
  target_link_libraries(${target} PRIVATE dualpose_warnings)
endfunction()
