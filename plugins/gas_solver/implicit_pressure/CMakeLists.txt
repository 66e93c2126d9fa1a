# The "implicit_pressure_gas" plugin: the default gas solver (implicit pressure-correction, ICE /
# SIMPLE family, on the core's MAC grid). The solver is compiled once into a STATIC library (PIC,
# hidden visibility) that both the plugin module and the physics tests link: Eigen's sparse solvers
# are slow to compile, so the tests do not recompile them (the other kinds use INTERFACE targets).
# The discrete equations come from ../common (hsdpm_gas_solver_common), shared with kinsol.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(hsdpm_gas_solver_implicit_pressure_models STATIC implicit_pressure.cpp)
target_include_directories(hsdpm_gas_solver_implicit_pressure_models
                           PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_libraries(hsdpm_gas_solver_implicit_pressure_models PUBLIC hsdpm::sdk
                      hsdpm_gas_solver_common PRIVATE Eigen3::Eigen)
set_target_properties(hsdpm_gas_solver_implicit_pressure_models PROPERTIES
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(hsdpm_gas_solver_implicit_pressure_models PRIVATE -fno-gnu-unique)

hsdpm_add_plugin(hsdpm_gas_solver_implicit_pressure SOURCES implicit_pressure_plugin.cpp)
target_link_libraries(hsdpm_gas_solver_implicit_pressure PRIVATE
                      hsdpm_gas_solver_implicit_pressure_models)
