# Misbehaving plain-C plugins for `hsdpm plugins check` (tests/cli/test_plugins_check.cpp), each in
# the folder fixture-plugins/check of the build, outside every search path, never installed.
set(check_fixtures
  nan_drag:CHECK_NAN_DRAG
  negative_drag:CHECK_NEGATIVE_DRAG
  energy_gain:CHECK_ENERGY_GAIN
  out_of_window:CHECK_OUT_OF_WINDOW
  wrong_cdf:CHECK_WRONG_CDF
  drifting_gas:CHECK_DRIFTING_GAS
  forgetful_gas:CHECK_FORGETFUL_GAS
  crash_drag:CHECK_CRASH)
foreach(variant IN LISTS check_fixtures)
  string(REPLACE ":" ";" parts "${variant}")
  list(GET parts 0 name)
  list(GET parts 1 define)
  hsdpm_add_plugin(hsdpm_check_${name} C NO_INSTALL SOURCES check_fixtures.c
                   OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/check")
  target_compile_definitions(hsdpm_check_${name} PRIVATE ${define} FIXTURE_NAME="check_${name}")
  target_link_libraries(hsdpm_check_${name} PRIVATE m)
endforeach()
# The crash must be a real SIGSEGV in sanitized builds too, not UBSan's report of the null store.
target_compile_options(hsdpm_check_crash_drag PRIVATE -fno-sanitize=all)
target_link_options(hsdpm_check_crash_drag PRIVATE -fno-sanitize=all)
