# The plugin ABI: struct layout against the committed manifest, exported symbols of every plugin,
# and the loader's refusals with deliberately broken fixture plugins.
add_executable(hsdpm_abi_layout abi_layout.c)
set_target_properties(hsdpm_abi_layout PROPERTIES C_STANDARD 11)
target_link_libraries(hsdpm_abi_layout PRIVATE hsdpm::abi)

# C++ must see the same layout as C: compile the same file as C++17 too (static asserts only).
add_library(hsdpm_abi_cxx_check OBJECT abi_as_cxx.cpp)
target_link_libraries(hsdpm_abi_cxx_check PRIVATE hsdpm::abi)

hsdpm_add_gtest(abi_test SOURCES layout_test.cpp symbols_test.cpp LABELS abi)
target_compile_definitions(abi_test PRIVATE
  HSDPM_ABI_LAYOUT_EXE="$<TARGET_FILE:hsdpm_abi_layout>"
  HSDPM_ABI_MANIFEST="${PROJECT_SOURCE_DIR}/docs/abi/hsdpm_abi_v1.txt")
add_dependencies(abi_test hsdpm_abi_layout)

hsdpm_add_gtest(loader_test SOURCES loader_test.cpp LABELS abi loader)
# The tests need every plugin and fixture built.
get_property(hsdpm_all_plugins GLOBAL PROPERTY HSDPM_PLUGIN_TARGETS)
add_dependencies(abi_test ${hsdpm_all_plugins})
add_dependencies(loader_test ${hsdpm_all_plugins})
