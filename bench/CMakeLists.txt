# Benchmarks (Google Benchmark), each beside a baseline measured in the same run.

# ---- dualpose_core_bench: kinematics core -----------------------------------------------------
# ns per call of cay_n, its inverse, S, T, every conversion, composition and inverse, beside plain
# Eigen 4x4 baselines in the same binary. Table: python3 tools/bench_table.py (BENCHMARKS.md).
find_package(benchmark REQUIRED)
add_executable(dualpose_core_bench core_bench.cpp)
target_link_libraries(dualpose_core_bench PRIVATE dualpose::core benchmark::benchmark)
dualpose_set_warnings(dualpose_core_bench)
# ---- end dualpose_core_bench --------------------------------------------------------------------

# ---- dualpose_integrator_bench, dualpose_accuracy_cost: the integrator -------------------------
# ns per BodyIntegrator::push (method x hold x order) beside a 4x4 SE(3)-exponential baseline in the
# same binary (table: python3 tools/integrator_bench_table.py); and the accuracy-versus-cost study,
# a plain executable printing CSV (plot: python3 tools/plot_accuracy.py). See BENCHMARKS.md.
find_package(benchmark REQUIRED)
add_executable(dualpose_integrator_bench integrator_bench.cpp)
target_link_libraries(dualpose_integrator_bench PRIVATE dualpose::core dualpose::motions benchmark::benchmark)
dualpose_set_warnings(dualpose_integrator_bench)
add_executable(dualpose_accuracy_cost accuracy_cost.cpp)
target_link_libraries(dualpose_accuracy_cost PRIVATE dualpose::core dualpose::motions)
dualpose_set_warnings(dualpose_accuracy_cost)
# ---- end dualpose_integrator_bench, dualpose_accuracy_cost --------------------------------------

# ---- dualpose_lcm_raw_bench: raw LCM baseline --------------------------------------------------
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

# ---- dualpose_lcm_bridge_bench: LCM twist -> LCM pose through dualposed -------------------------
# Starts build/bin/dualposed --lcm and measures twist -> pose latency and burst throughput beside the
# raw baseline of lcm_raw.cpp, in the same run. Networked: run inside tools/netns.sh.
if(TARGET dualpose_lcm AND TARGET dualposed)
  find_package(Threads REQUIRED)
  add_executable(dualpose_lcm_bridge_bench lcm_bridge.cpp)
  target_link_libraries(dualpose_lcm_bridge_bench PRIVATE dualpose::lcm dualpose::process Threads::Threads)
  target_compile_definitions(dualpose_lcm_bridge_bench PRIVATE DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Two raw hops through a relay process: the baseline of --interleaved (bench/lcm_relay.cpp).
  add_executable(dualpose_lcm_relay lcm_relay.cpp)
  target_link_libraries(dualpose_lcm_relay PRIVATE dualpose::lcm)
  dualpose_set_warnings(dualpose_lcm_relay)
  add_dependencies(dualpose_lcm_bridge_bench dualposed dualpose_lcm_relay)
  dualpose_set_warnings(dualpose_lcm_bridge_bench)
endif()
# ---- end dualpose_lcm_bridge_bench ---------------------------------------------------------------

# ---- dualpose_lcm_send_bench: the bridge's sustained pose output (issue 22, item 1) -------------
# Datagrams per second out of a real LcmBridge (batched sendmmsg, and lcm_publish per message)
# beside one thread of bare lcm_publish of the same messages, in the same run. Networked: run
# inside tools/netns.sh (BENCHMARKS.md "LCM pose output").
if(TARGET dualposed_lcm_transport)
  add_executable(dualpose_lcm_send_bench lcm_send.cpp)
  target_link_libraries(dualpose_lcm_send_bench PRIVATE dualposed_lcm_transport dualpose::lcm Threads::Threads)
  dualpose_set_warnings(dualpose_lcm_send_bench)
endif()
# ---- end dualpose_lcm_send_bench -----------------------------------------------------------------

# ---- relay: the thinnest possible service, the latency baseline ------------------------------
# A plain Cyclone C program; self-contained so that the Google Benchmark targets need nothing of it.
if(DUALPOSE_BUILD_SERVICE AND TARGET dualpose::idl_dds)
  add_executable(dualpose_relay relay.c)
  set_target_properties(dualpose_relay PROPERTIES OUTPUT_NAME relay C_STANDARD 11 C_STANDARD_REQUIRED ON)
  target_link_libraries(dualpose_relay PRIVATE dualpose::idl_dds)
  target_compile_options(dualpose_relay PRIVATE -Wall -Wextra -Wpedantic)
endif()
# ---- end relay -----------------------------------------------------------------------------------

# ---- dualpose_service_load: the service over DDS ------------------------------------------------
# Load side of the latency / throughput / memory benchmarks against dualposed, the relay and a raw
# twist sink, one JSON line per result. Networked: tools/bench_service.sh runs it inside
# tools/netns.sh and prints the tables of BENCHMARKS.md ("Service over DDS").
if(DUALPOSE_BUILD_SERVICE AND TARGET dualpose_dds)
  find_package(CLI11 REQUIRED)
  add_executable(dualpose_service_load service_load.cpp)
  target_link_libraries(dualpose_service_load PRIVATE dualpose::dds CLI11::CLI11)
  dualpose_set_warnings(dualpose_service_load)
endif()
# ---- end dualpose_service_load ------------------------------------------------------------------

# ---- dualpose_soak: the soak's meter -----------------------------------------------------------
# Counts every pose of every DDS topic and LCM channel of dualposed against what `dualpose send`
# wrote, latency per interval, dualposed's RSS. tools/soak.sh runs it (and the ctest soak.short).
if(TARGET dualposed_app AND TARGET dualpose_dds AND TARGET dualpose_lcm)
  find_package(CLI11 REQUIRED)
  add_executable(dualpose_soak soak.cpp)
  target_link_libraries(dualpose_soak PRIVATE dualposed_app dualpose::dds dualpose::lcm CLI11::CLI11)
  dualpose_set_warnings(dualpose_soak)
  if(DUALPOSE_BUILD_TESTS)
    # The CI form: 60 s of 10 bodies at 100 Hz (1000 twists/s, 12 000 poses/s to the meter), half
    # the load this 2-core machine held loss-free while shared (BENCHMARKS.md, "Soak"); it takes
    # both cores of the ctest -j budget, so at most light tests run beside it.
    add_test(NAME soak.short COMMAND bash ${PROJECT_SOURCE_DIR}/tools/soak.sh --seconds 60 --bodies 10 --rate 100
                                     --build-dir ${PROJECT_BINARY_DIR})
    # 77: tools/netns.sh could not make the private namespace here (it says why).
    set_tests_properties(soak.short PROPERTIES LABELS soak PROCESSORS 2 TIMEOUT 300 SKIP_RETURN_CODE 77)
  endif()
endif()
# ---- end dualpose_soak ----------------------------------------------------------------------------

# ---- dualpose_million_bodies: one instance with 10^6 bodies ------------------------------------
# RSS per body, body creation, push cost with 10^6 live, and a catch-up's worst twist latency
# and a checkpoint's under one lock vs in chunks, with the real Pipeline and a real DdsPoseSink.
# JSON lines. Networked:
# run inside tools/netns.sh (BENCHMARKS.md "A million bodies").
if(TARGET dualposed_app)
  find_package(Threads REQUIRED)
  add_executable(dualpose_million_bodies million_bodies.cpp)
  target_link_libraries(dualpose_million_bodies PRIVATE dualposed_app Threads::Threads)
  dualpose_set_warnings(dualpose_million_bodies)
endif()
# ---- end dualpose_million_bodies ----------------------------------------------------------------

# ---- dualpose_checkpoint_bench: the checkpoint file ---------------------------------------------
# Encoding and atomically writing 10^4 bodies' states, beside a plain write of the same bytes.
if(TARGET dualposed_app)
  add_executable(dualpose_checkpoint_bench checkpoint_bench.cpp)
  target_link_libraries(dualpose_checkpoint_bench PRIVATE dualposed_app benchmark::benchmark)
  dualpose_set_warnings(dualpose_checkpoint_bench)
endif()
# ---- end dualpose_checkpoint_bench --------------------------------------------------------------

# ---- dualpose_shard_bench: a shard's twist, owned or kept --------------------------------------
# ns per twist through the pipeline: unsharded (the baseline), a shard's own body, another's (kept).
if(TARGET dualposed_app)
  add_executable(dualpose_shard_bench shard_bench.cpp)
  target_link_libraries(dualpose_shard_bench PRIVATE dualposed_app benchmark::benchmark)
  dualpose_set_warnings(dualpose_shard_bench)
endif()
# ---- end dualpose_shard_bench --------------------------------------------------------------------

# ---- dualpose_flight_recorder_bench: the flight recorder's cost per twist -----------------------
# ns per twist through the pipeline with `--record` on (a real MCAP file) beside recording off.
if(TARGET dualposed_app)
  add_executable(dualpose_flight_recorder_bench flight_recorder_bench.cpp)
  target_link_libraries(dualpose_flight_recorder_bench PRIVATE dualposed_app benchmark::benchmark)
  dualpose_set_warnings(dualpose_flight_recorder_bench)
endif()
# ---- end dualpose_flight_recorder_bench ---------------------------------------------------------

# ---- dualpose_mcap_bench: the MCAP recorder (issue 21) -------------------------------------------
# Recording rate with zstd, lz4 and none, CPU per message and bytes per pose update, for `dualpose
# record`'s path and the service's flight recorder's, beside raw writes of the same bytes; and one
# push's cost beside one memcpy. No network. See BENCHMARKS.md, "MCAP recorder".
if(TARGET dualpose_recording)
  find_package(benchmark REQUIRED)
  add_executable(dualpose_mcap_bench mcap_bench.cpp)
  target_link_libraries(dualpose_mcap_bench PRIVATE dualpose::recording benchmark::benchmark)
  dualpose_set_warnings(dualpose_mcap_bench)
endif()
# ---- end dualpose_mcap_bench -------------------------------------------------------------------

# The benchmarks build on request, `cmake --build build --target <name>` (each command in
# BENCHMARKS.md names its targets) or `--target benchmarks` for all of them, and not with
# `cmake --build build`: they are not tests, and compiling them at -O3 is ~150 s of CPU that the test
# command (tools/test.sh, CI's 20 minutes on 2 cores) cannot spare. dualpose_soak is the
# exception: ctest's soak.short runs it.
get_property(DUALPOSE_BENCH_TARGETS DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
list(REMOVE_ITEM DUALPOSE_BENCH_TARGETS dualpose_soak)
if(DUALPOSE_BENCH_TARGETS)
  set_target_properties(${DUALPOSE_BENCH_TARGETS} PROPERTIES EXCLUDE_FROM_ALL ON)
  add_custom_target(benchmarks)
  add_dependencies(benchmarks ${DUALPOSE_BENCH_TARGETS})
endif()
