# Superblocks (runtime/graph/superblock.*): flattening against hand-flattened copies (same
# bits), the analytic answer of a nested example, hierarchical names, and the bad-input messages.
aeroblocks_add_test(superblock_tests superblock_test.cc)

# The edit verbs (editor-cli/superblock_commands.cc), report and dot, in process (editor-cli's
# aeroblocks_editing library).
aeroblocks_add_test(superblock_cli_tests superblock_cli_test.cc LIBS aeroblocks_editing)
