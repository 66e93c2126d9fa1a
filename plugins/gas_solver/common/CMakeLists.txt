# The discrete gas equations shared by the gas-solver plugins (implicit_pressure, kinsol): one
# STATIC library, position-independent (CMAKE_POSITION_INDEPENDENT_CODE is ON for the tree) and
# with hidden visibility, linked into each plugin module, so that each .so still exports only
# hsdpm_plugin_entry.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(hsdpm_gas_solver_common STATIC mac_discretisation.cpp)
target_include_directories(hsdpm_gas_solver_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_libraries(hsdpm_gas_solver_common PUBLIC hsdpm::sdk Eigen3::Eigen)
set_target_properties(hsdpm_gas_solver_common PROPERTIES
                      POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(hsdpm_gas_solver_common PRIVATE -fno-gnu-unique)
