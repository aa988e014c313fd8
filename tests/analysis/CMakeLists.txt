# Linearization, mode tracking, flutter and the GA design (analysis/).
if(TARGET aeroblocks_analysis)
  aeroblocks_add_test(analysis_tests linearize_test.cc tracking_test.cc flutter_test.cc LIBS aeroblocks_analysis)
  target_compile_definitions(analysis_tests PRIVATE AEROBLOCKS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The GA design tests (design_test.cc, design_bact_test.cc) are unfinished: see issue 4's note.
  aeroblocks_add_test(analysis_cli_tests cli_test.cc)
  target_compile_definitions(analysis_cli_tests PRIVATE AEROBLOCKS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             AEROBLOCKS_BINARY="$<TARGET_FILE:aeroblocks>")
  add_dependencies(analysis_cli_tests aeroblocks)
endif()
