# Deliberately broken plugins for the loader tests: one variant of fixture_plugin.c per loader
# check. Built outside the plugin search path, never installed.
set(fixture_variants
  valid:
  not_a_plugin:FIXTURE_NO_ENTRY
  null_entry:FIXTURE_NULL_ENTRY
  wrong_major:FIXTURE_WRONG_MAJOR
  small_header:FIXTURE_SMALL_HEADER
  must_understand:FIXTURE_MUST_UNDERSTAND
  missing_function:FIXTURE_MISSING_FUNCTION
  duplicate:FIXTURE_DUPLICATE
  bad_schema:FIXTURE_BAD_SCHEMA
  no_models:FIXTURE_NO_MODELS)
foreach(variant IN LISTS fixture_variants)
  string(REPLACE ":" ";" parts "${variant}")
  list(GET parts 0 name)
  list(LENGTH parts n)
  hsdpm_add_plugin(hsdpm_fixture_${name} C NO_INSTALL SOURCES fixture_plugin.c
                   OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}")
  if(n GREATER 1)
    list(GET parts 1 define)
    if(define)
      target_compile_definitions(hsdpm_fixture_${name} PRIVATE ${define})
    endif()
  endif()
endforeach()

# Two libraries in one folder defining the same drag model: both refused, neither used.
foreach(copy a b)
  hsdpm_add_plugin(hsdpm_fixture_twin_${copy} C NO_INSTALL SOURCES fixture_plugin.c
                   OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/twins")
  target_compile_definitions(hsdpm_fixture_twin_${copy} PRIVATE FIXTURE_MODEL_NAME="twin_drag")
endforeach()

# A drag law that aborts the process when evaluated (a crash in the middle of a run), in a folder
# of its own: the study tests check that one crashing run does not stop the others.
hsdpm_add_plugin(hsdpm_fixture_aborting C NO_INSTALL SOURCES fixture_plugin.c
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/aborting")
target_compile_definitions(hsdpm_fixture_aborting PRIVATE FIXTURE_ABORTS FIXTURE_MODEL_NAME="aborting_drag")

# A C++ SDK plugin whose constructor throws: create() must return a status and the message.
hsdpm_add_plugin(hsdpm_fixture_throwing NO_INSTALL SOURCES throwing_plugin.cpp
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}")

# A fake gas solver (no physics; plug flow, retries and failures on request) for the gas-run tests.
hsdpm_add_plugin(hsdpm_fixture_fake_gas_solver C NO_INSTALL SOURCES fake_gas_solver.c
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}")
target_link_libraries(hsdpm_fixture_fake_gas_solver PRIVATE m)
# The same with part of the ABI 1.2 state entry (save_state only), which the loader refuses; in a
# folder of its own (the scans of the fixture folder count their refusals).
hsdpm_add_plugin(hsdpm_fixture_partial_state C NO_INSTALL SOURCES fake_gas_solver.c
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/partial_state")
target_compile_definitions(hsdpm_fixture_partial_state PRIVATE FAKE_PARTIAL_STATE)
target_link_libraries(hsdpm_fixture_partial_state PRIVATE m)

# A library that crashes in its entry point (SIGSEGV), in a folder of its own: discovery refuses it
# after a trial load in a child process, and every other plugin and command keeps working.
hsdpm_add_plugin(hsdpm_fixture_crash_in_entry C NO_INSTALL SOURCES fixture_plugin.c
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/crash_in_entry")
target_compile_definitions(hsdpm_fixture_crash_in_entry PRIVATE FIXTURE_CRASH_IN_ENTRY)

# A drag model named like a built-in one (gidaspow), in a folder of its own: put first on the search
# path it shadows the built-in, which validate and run say.
hsdpm_add_plugin(hsdpm_fixture_shadow C NO_INSTALL SOURCES fixture_plugin.c
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/shadow")
target_compile_definitions(hsdpm_fixture_shadow PRIVATE FIXTURE_MODEL_NAME="gidaspow")

# A valid plugin whose descriptors say ABI 1.0 (built as against the 1.0 headers), in a folder of its
# own: it loads and runs on this host of a later minor (loader_test).
hsdpm_add_plugin(hsdpm_fixture_abi_1_0 C NO_INSTALL SOURCES fixture_plugin.c
                 OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/abi_1_0")
target_compile_definitions(hsdpm_fixture_abi_1_0 PRIVATE FIXTURE_ABI_1_0)

# Plugins that misbehave as a first draft does, one library per fault (faulty_plugins.c), in a
# folder of their own: the core's checks of plugin results stop each run naming the plugin
# (tests/cli/test_plugin_fault.cpp).
foreach(fault NAN_DRAG NEGATIVE_DRAG HUGE_DRAG STRONG_DRAG SEGFAULT_DRAG ENERGY_GAIN_COLLISION NAN_COLLISION OUT_OF_WINDOW_SIZES)
  string(TOLOWER "${fault}" name)
  hsdpm_add_plugin(hsdpm_fixture_faulty_${name} C NO_INSTALL SOURCES faulty_plugins.c
                   OUTPUT_DIRECTORY "${HSDPM_FIXTURE_PLUGIN_DIR}/faulty")
  target_compile_definitions(hsdpm_fixture_faulty_${name} PRIVATE FAULT_${fault})
  target_link_libraries(hsdpm_fixture_faulty_${name} PRIVATE m)
  list(APPEND hsdpm_faulty_fixtures hsdpm_fixture_faulty_${name})
endforeach()
set_property(GLOBAL PROPERTY HSDPM_FAULTY_FIXTURES ${hsdpm_faulty_fixtures})
# The crash must be a real SIGSEGV in sanitized builds too, not UBSan's report of the null store.
target_compile_options(hsdpm_fixture_faulty_segfault_drag PRIVATE -fno-sanitize=all)
target_link_options(hsdpm_fixture_faulty_segfault_drag PRIVATE -fno-sanitize=all)
