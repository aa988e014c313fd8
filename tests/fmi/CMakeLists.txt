# FMI export and import tests (docs/fmi.md). Two hand-written FMU libraries that break the
# standard (a failing fmi2DoStep, a missing one) are built beside the tests.
if(NOT TARGET aeroblocks_fmi)
  return()
endif()
add_library(fmi_stub_failing MODULE stub_fmu.cc)
add_library(fmi_stub_missing MODULE stub_fmu.cc)
target_compile_definitions(fmi_stub_missing PRIVATE STUB_OMIT_DO_STEP)
foreach(stub fmi_stub_failing fmi_stub_missing)
  target_include_directories(${stub} PRIVATE ${CMAKE_SOURCE_DIR})
endforeach()

aeroblocks_add_test(fmi_tests fmi_test.cc LIBS aeroblocks_fmi aeroblocks_allocation_counter)
target_compile_definitions(fmi_tests PRIVATE
  "FMI_TEST_DATA=\"${CMAKE_SOURCE_DIR}/diagrams/fmi\""
  "FMI_STUB_FAILING=\"$<TARGET_FILE:fmi_stub_failing>\""
  "FMI_STUB_MISSING=\"$<TARGET_FILE:fmi_stub_missing>\"")
add_dependencies(fmi_tests aeroblocks aeroblocks_fmu fmi_stub_failing fmi_stub_missing)
