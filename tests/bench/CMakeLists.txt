# Host benchmarks of each node's loop pass and the 1 kHz loop jitter next to cyclictest
#. Reported, never gated: the CTest entries only prove the tools run.
if(FW_TARGET OR NOT TARGET sim_timing_record)
  return()
endif()
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(step_bench step_bench.cpp)
  target_link_libraries(step_bench PRIVATE sim_timing_record benchmark::benchmark fw_warnings)
  add_test(NAME step_bench COMMAND step_bench --benchmark_min_time=0.05 --benchmark_out=step_bench.json
                                   --benchmark_out_format=json)
  set_tests_properties(step_bench PROPERTIES LABELS "host;bench" TIMEOUT 300)
endif()
add_test(NAME timing_jitter COMMAND timing_jitter --seconds 2 --out timing_jitter.json)
set_tests_properties(timing_jitter PROPERTIES LABELS "host;bench;jitter" TIMEOUT 120)
