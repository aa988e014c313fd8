add_executable(runtime_bench runtime_bench.cc)
target_link_libraries(runtime_bench PRIVATE aeroblocks_blocks aeroblocks_runtime benchmark::benchmark)
target_compile_definitions(runtime_bench PRIVATE AEROBLOCKS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
