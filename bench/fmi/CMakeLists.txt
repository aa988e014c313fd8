# Cost of stepping an exported FMU against the diagram's own cost (docs/performance.md, "FMI").
if(NOT TARGET aeroblocks_fmi)
  return()
endif()
add_executable(fmi_bench fmi_bench.cc)
target_link_libraries(fmi_bench PRIVATE aeroblocks_blocks aeroblocks_fmi benchmark::benchmark)
target_compile_definitions(fmi_bench PRIVATE "FMI_TEST_DATA=\"${CMAKE_SOURCE_DIR}/diagrams/fmi\"")
add_dependencies(fmi_bench aeroblocks_fmu)
