# The plugin ABI (C headers), the plugin SDK (header-only C++), the core library and the command.
# Each layer has its own include root, so that a plugin (linking hsdpm::sdk or hsdpm::abi) cannot
# include a core header: abi/include (hsdpm/abi/), sdk/include (hsdpm/sdk/ and the generated
# hsdpm/version.h), include (the core's hsdpm/<part>/). docs/architecture.md draws the layers.
configure_file(sdk/version.h.in "${CMAKE_CURRENT_BINARY_DIR}/sdk/include/hsdpm/version.h" @ONLY)

add_library(hsdpm_abi INTERFACE)
add_library(hsdpm::abi ALIAS hsdpm_abi)
set_target_properties(hsdpm_abi PROPERTIES EXPORT_NAME abi)
target_include_directories(hsdpm_abi INTERFACE
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/abi/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")

add_library(hsdpm_sdk INTERFACE)
add_library(hsdpm::sdk ALIAS hsdpm_sdk)
set_target_properties(hsdpm_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(hsdpm_sdk INTERFACE
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sdk/include>"
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/sdk/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(hsdpm_sdk INTERFACE hsdpm_abi nlohmann_json::nlohmann_json)
target_compile_features(hsdpm_sdk INTERFACE cxx_std_17)

add_library(hsdpm_core STATIC
  src/plugin/library.cpp
  src/plugin/child_process.cpp
  src/plugin/registry.cpp
  src/plugin/models.cpp
  src/plugin/conformance.cpp
  src/plugin/host_services.cpp
  src/plugin/sha256.cpp
  src/schema/schema.cpp
  src/config/json_file.cpp
  src/config/case_schema.cpp
  src/config/case.cpp
  src/config/overrides.cpp
  src/schema/suggest.cpp
  src/config/docs.cpp
  src/particles/particles.cpp
  src/particles/placement.cpp
  src/io/atomic_file.cpp
  src/io/csv_writer.cpp
  src/io/progress.cpp
  src/control/interrupt.cpp
  src/simulation/granular_run.cpp
  src/collisions/engine.cpp
  src/collisions/invariants.cpp
  src/gas/grid.cpp
  src/gas/fields.cpp
  src/gas/boundary.cpp
  src/gas/probes.cpp
  src/io/time_series_csv.cpp
  src/io/checkpoint.cpp
  src/io/vtk.cpp
  src/io/hdf5_snapshots.cpp
  src/simulation/gas_run.cpp
  src/simulation/run_common.cpp
  src/coupling/void_fraction.cpp
  src/coupling/coupling.cpp
  src/simulation/coupled_run.cpp
  src/analysis/spectrum.cpp
  src/analysis/probe_statistics.cpp
  src/analysis/bubbles.cpp
  src/analysis/fine_grid.cpp
  src/analysis/tracking.cpp
  src/analysis/snapshots.cpp
  src/analysis/run_analysis.cpp
  src/study/study.cpp
  src/study/confounds.cpp
  src/study/runner.cpp
  src/study/report.cpp
  src/simulation/run_driver.cpp
  src/simulation/crash_report.cpp
  src/simulation/checkpoint_state.cpp
  src/simulation/resume.cpp
  src/simulation/outputs.cpp
  src/simulation/outputs_csv.cpp
  src/simulation/snapshot_vtk.cpp
  src/simulation/snapshot_hdf5.cpp
)
add_library(hsdpm::core ALIAS hsdpm_core)
# hsdpm/revision.h (the git revision, for study.json): regenerated at every build, private to the core.
add_custom_target(hsdpm_revision
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/private/hsdpm/revision.h -P "${PROJECT_SOURCE_DIR}/cmake/revision.cmake"
  BYPRODUCTS "${CMAKE_CURRENT_BINARY_DIR}/private/hsdpm/revision.h"
  COMMENT "git revision")
add_dependencies(hsdpm_core hsdpm_revision)
target_include_directories(hsdpm_core PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/private")
# For the provenance record of case.resolved.json (src/config/case.cpp).
set_property(SOURCE src/config/case.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             HSDPM_BUILD_NATIVE=$<BOOL:${HSDPM_NATIVE_IN_EFFECT}>)
set_target_properties(hsdpm_core PROPERTIES EXPORT_NAME core OUTPUT_NAME hsdpm)
# The core's headers install under include/hsdpm-core, apart from the ABI and SDK, so that an
# installed plugin cannot include them either.
target_include_directories(hsdpm_core PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hsdpm-core>")
# snapshots.h5 (io/hdf5_snapshots.cpp): the shared HDF5 library by its path rather than the
# HDF5::HDF5 target, so that the installed package's static hsdpm::core needs no find_package(HDF5)
# in its users (which needs the C language enabled there); libhdf5.so brings its own dependencies.
target_link_libraries(hsdpm_core PUBLIC hsdpm_sdk nlohmann_json::nlohmann_json
                      PRIVATE ${CMAKE_DL_LIBS} "${HDF5_C_LIBRARY_hdf5}")
target_include_directories(hsdpm_core PRIVATE ${HDF5_C_INCLUDE_DIRS})
# The FFT of the spectra (analysis/spectrum.cpp): Eigen's header-only FFT module, by its include
# folder only, so that the installed static hsdpm::core asks nothing of its users.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
get_target_property(hsdpm_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(hsdpm_core SYSTEM PRIVATE ${hsdpm_eigen_include})
target_compile_definitions(hsdpm_core PRIVATE
  HSDPM_PLUGIN_DIR_FROM_BIN="${HSDPM_PLUGIN_DIR_FROM_BIN}")

add_executable(hsdpm app/main.cpp app/analyze_command.cpp app/plugins_command.cpp app/study_command.cpp app/study_mpi.cpp)
target_link_libraries(hsdpm PRIVATE hsdpm_core CLI11::CLI11)
# Studies over MPI ranks (mpirun -n R hsdpm study ...), when MPI is found (Debian's libopenmpi-dev);
# only the command links it, so the core library and plugins never depend on MPI.
if(HSDPM_MPI_FOUND)
  target_link_libraries(hsdpm PRIVATE MPI::MPI_C)
  # The C API only: OpenMPI's and MPICH's headers would otherwise pull in their deprecated C++ bindings.
  target_compile_definitions(hsdpm PRIVATE HSDPM_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

install(TARGETS hsdpm_abi hsdpm_sdk hsdpm_core EXPORT hsdpmTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(TARGETS hsdpm RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY abi/include/hsdpm sdk/include/hsdpm DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/sdk/include/hsdpm/version.h"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/hsdpm")
install(DIRECTORY include/hsdpm DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/hsdpm-core"
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
