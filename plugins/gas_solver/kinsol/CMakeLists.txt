# The "kinsol_gas" plugin: the fully implicit Newton-Krylov gas solver on SUNDIALS KINSOL, on the
# discrete equations of ../common. SUNDIALS is linked into the plugin module only (PRIVATE): the
# core never sees it and the ABI carries plain arrays. Debian 12's libsundials-dev (6.4) ships a
# CMake package (SUNDIALSConfig.cmake); where a distribution lacks it, the libraries are found by
# name. Without SUNDIALS the plugin is skipped with a message (the rest of the tree builds).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 QUIET CONFIG)
set(hsdpm_sundials_libs "")
if(TARGET SUNDIALS::kinsol_shared AND TARGET SUNDIALS::nvecserial_shared)
  set(hsdpm_sundials_libs SUNDIALS::kinsol_shared SUNDIALS::nvecserial_shared)
  foreach(extra sunlinsolspgmr_shared sunlinsolspbcgs_shared generic_shared)
    if(TARGET SUNDIALS::${extra})
      list(APPEND hsdpm_sundials_libs SUNDIALS::${extra})
    endif()
  endforeach()
else()
  find_path(HSDPM_SUNDIALS_INCLUDE kinsol/kinsol.h)
  foreach(lib sundials_kinsol sundials_nvecserial sundials_sunlinsolspgmr sundials_sunlinsolspbcgs)
    find_library(HSDPM_LIB_${lib} ${lib})
    if(HSDPM_LIB_${lib})
      list(APPEND hsdpm_sundials_libs "${HSDPM_LIB_${lib}}")
    endif()
  endforeach()
  if(NOT HSDPM_SUNDIALS_INCLUDE OR NOT HSDPM_LIB_sundials_kinsol OR NOT HSDPM_LIB_sundials_nvecserial)
    set(hsdpm_sundials_libs "")
  endif()
endif()
if(NOT hsdpm_sundials_libs)
  message(STATUS "hsdpm: SUNDIALS (KINSOL) not found, the kinsol gas solver is not built "
                 "(install libsundials-dev, scripts/install-deps.sh)")
  set(HSDPM_HAVE_KINSOL OFF CACHE INTERNAL "")
  return()
endif()
set(HSDPM_HAVE_KINSOL ON CACHE INTERNAL "")

add_library(hsdpm_gas_solver_kinsol_models STATIC kinsol_solver.cpp)
target_include_directories(hsdpm_gas_solver_kinsol_models PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/../..")
if(HSDPM_SUNDIALS_INCLUDE)
  target_include_directories(hsdpm_gas_solver_kinsol_models PRIVATE "${HSDPM_SUNDIALS_INCLUDE}")
endif()
target_link_libraries(hsdpm_gas_solver_kinsol_models PUBLIC hsdpm::sdk
                      PRIVATE hsdpm_gas_solver_common Eigen3::Eigen ${hsdpm_sundials_libs})
set_target_properties(hsdpm_gas_solver_kinsol_models PROPERTIES
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(hsdpm_gas_solver_kinsol_models PRIVATE -fno-gnu-unique)

hsdpm_add_plugin(hsdpm_gas_solver_kinsol SOURCES kinsol_plugin.cpp)
target_link_libraries(hsdpm_gas_solver_kinsol PRIVATE hsdpm_gas_solver_kinsol_models)
