# Out of tree: install hsdpm to a temporary prefix, build both example plugins against that prefix
# only, and run the installed hsdpm on them. The core is not rebuilt.
add_test(NAME install.out_of_tree_plugins
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree.sh" "${PROJECT_BINARY_DIR}"
                 "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/out_of_tree")
set_tests_properties(install.out_of_tree_plugins PROPERTIES LABELS "install" TIMEOUT 600)
