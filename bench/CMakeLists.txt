# Benchmarks (Google Benchmark), each beside a baseline measured in the same run.

# ---- dualpose_lcm_raw_bench: raw LCM baseline (issue 5, item 5) --------------------------------
# One-way publish -> subscribe latency (paced, percentiles) and burst throughput of a twist_t-sized
# message over liblcm; the service's LCM twist -> pose figures are read against it. Networked: run
# inside tools/netns.sh. Prints JSON lines.
if(TARGET dualpose_lcm)
  find_package(Threads REQUIRED)
  add_executable(dualpose_lcm_raw_bench lcm_raw.cpp)
  target_link_libraries(dualpose_lcm_raw_bench PRIVATE dualpose::lcm Threads::Threads)
  dualpose_set_warnings(dualpose_lcm_raw_bench)
endif()
# ---- end dualpose_lcm_raw_bench ------------------------------------------------------------------
