# Tests of the plot library and of the diagram-editing layer of the CLI. The editing sources
# are linked directly (the lead's editor-cli/CMakeLists.txt builds the final binary).
set(EDITOR_CLI_DIR ${CMAKE_SOURCE_DIR}/editor-cli)

if(TARGET aeroblocks_plot)
  set(plot_test_libs aeroblocks_plot)
  if(Qt6_FOUND)
    # The test decodes the PNG it rendered with QImage to check pixels.
    list(APPEND plot_test_libs Qt6::Gui)
  endif()
  aeroblocks_add_test(plot_tests plot_test.cc LIBS ${plot_test_libs})
endif()
