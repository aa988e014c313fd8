add_executable(cfd_bench cfd_bench.cc)
target_link_libraries(cfd_bench PRIVATE aeroblocks_cfd benchmark::benchmark)
