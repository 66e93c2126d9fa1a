# Unit tests of the core (label: unit): the case-file schema validator, suggestions, --set
# overrides, case validation and the generated config reference.
hsdpm_add_gtest(hsdpm_unit_config
  SOURCES test_schema.cpp test_suggest.cpp test_overrides.cpp test_case.cpp test_config_docs.cpp test_input_errors.cpp
          test_paper_configs.cpp
  LABELS unit)

# docs/config.md is generated from the case schema: `cmake --build BUILD --target hsdpm_update_config_docs`
# rewrites it (the same text as `hsdpm docs config`).
add_executable(hsdpm_gen_config_docs "${PROJECT_SOURCE_DIR}/tools/gen_config_docs.cpp")
target_link_libraries(hsdpm_gen_config_docs PRIVATE hsdpm_core)
add_custom_target(hsdpm_update_config_docs
  COMMAND hsdpm_gen_config_docs "${PROJECT_SOURCE_DIR}/docs/config.md"
  COMMENT "Regenerating docs/config.md from the case schema"
  VERBATIM)

# The tests that resolve cases against the real registry need the built-in plugins built.
foreach(plugin hsdpm_size_distribution_basic hsdpm_collision_hard_sphere hsdpm_drag_classic)
  if(TARGET ${plugin})
    add_dependencies(hsdpm_unit_config ${plugin})
  endif()
endforeach()

# Particle storage and initial placement (random packing, lattice, file, initial velocities); the
# polydisperse tests sample the built-in lognormal plugin.
hsdpm_add_gtest(hsdpm_unit_particles SOURCES test_particles.cpp test_placement.cpp test_random.cpp LABELS unit)
if(TARGET hsdpm_size_distribution_basic)
  add_dependencies(hsdpm_unit_particles hsdpm_size_distribution_basic)
endif()

# The core's gas phase without a real solver: grid layout (the ABI's), hydrostatic start, inflow
# (time tables, jets), probe interpolation and probes.csv.
hsdpm_add_gtest(hsdpm_unit_gas SOURCES test_gas_grid.cpp test_gas_boundary.cpp test_gas_probes.cpp LABELS unit)

# The collision engine's calendar of a step's events (a private header of the engine).
hsdpm_add_gtest(hsdpm_unit_event_calendar SOURCES test_event_calendar.cpp LABELS unit)
target_include_directories(hsdpm_unit_event_calendar PRIVATE "${PROJECT_SOURCE_DIR}/core/src")

# The signal guard: a first SIGINT or SIGTERM only sets the flag, and guards nest.
hsdpm_add_gtest(hsdpm_unit_interrupt SOURCES test_interrupt.cpp LABELS unit)

# The void fraction of the gas cells from particle positions (exact disc-cell overlaps, issue 5).
hsdpm_add_gtest(hsdpm_unit_void_fraction SOURCES test_void_fraction.cpp LABELS unit)

# Outputs: the schedule of outputs at an interval, the ParaView snapshots (io/vtk.hpp) read back as
# ParaView reads them, snapshots.h5 read back with the HDF5 library, and checkpoints and the
# series a resumed run continues.
hsdpm_add_gtest(hsdpm_unit_io SOURCES test_vtk.cpp test_output_schedule.cpp test_hdf5_snapshots.cpp test_resume_io.cpp
                test_progress.cpp
                LABELS unit)
target_link_libraries(hsdpm_unit_io PRIVATE HDF5::HDF5)  # reads snapshots.h5 back

# Bed analysis (issue 22): the Welch spectrum and the statistics of probes.csv over windows, bubbles
# in synthetic void-fraction fields and on the analysis grid, bubble tracks, a synthetic run directory.
hsdpm_add_gtest(hsdpm_unit_analysis
  SOURCES test_spectrum.cpp test_probe_statistics.cpp test_bubbles.cpp test_tracking.cpp test_run_analysis.cpp
  LABELS unit)
# Study files: expansion, errors, the confound report and the report's statistics (issue 20); the
# resolution and confound tests resolve cases against the built-in plugins.
hsdpm_add_gtest(hsdpm_unit_study SOURCES test_study.cpp LABELS unit)
foreach(plugin hsdpm_size_distribution_basic hsdpm_collision_hard_sphere hsdpm_drag_classic
               hsdpm_gas_solver_implicit_pressure)
  if(TARGET ${plugin})
    add_dependencies(hsdpm_unit_study ${plugin})
  endif()
endforeach()
