# Round-trip cost of co-simulation on loopback (docs/cosim.md, "Performance").
add_executable(cosim_bench cosim_bench.cc)
target_link_libraries(cosim_bench PRIVATE aeroblocks_blocks aeroblocks_cosim benchmark::benchmark)
if(TARGET aeroblocks_cfd)
  target_link_libraries(cosim_bench PRIVATE aeroblocks_cfd)
endif()
