# Tests of the plot library and of the diagram-editing layer of the CLI.

set(plot_test_libs aeroblocks_plot)
if(Qt6_FOUND)
  # The test decodes the PNG it rendered with QImage to check pixels.
  list(APPEND plot_test_libs Qt6::Gui)
endif()
aeroblocks_add_test(plot_tests plot_test.cc LIBS ${plot_test_libs})

# The editing layer (editor-cli's aeroblocks_editing library), driven in process.
aeroblocks_add_test(editor_tests edit_test.cc describe_test.cc dot_test.cc workflow_test.cc LIBS aeroblocks_editing)
# The shipped diagrams (diagrams/bact_*.json) are read from the source tree.

# Malformed and hostile input through the built `aeroblocks` binary (exit codes and messages).
aeroblocks_add_test(bad_input_tests bad_input_test.cc)
add_dependencies(bad_input_tests aeroblocks)
