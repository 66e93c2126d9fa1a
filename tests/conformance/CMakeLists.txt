# One conformance suite that every plugin in the build runs (docs/abi.md, "Conformance").
hsdpm_add_gtest(conformance_test SOURCES conformance_test.cpp LABELS conformance)
get_property(hsdpm_all_plugins GLOBAL PROPERTY HSDPM_PLUGIN_TARGETS)
add_dependencies(conformance_test ${hsdpm_all_plugins})
