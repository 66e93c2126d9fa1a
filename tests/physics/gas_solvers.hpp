// tests/physics/gas_solvers.hpp - the gas solvers of the build, by model name, for tests that are
// run for each of them (TEST_P over gas_solver_names()). kinsol exists when SUNDIALS was found
// (HSDPM_HAVE_KINSOL, set by tests/physics/CMakeLists.txt).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "gas_solver/implicit_pressure/implicit_pressure.hpp"
#ifdef HSDPM_HAVE_KINSOL
#include "gas_solver/kinsol/kinsol_solver.hpp"
#endif

namespace hsdpm::test {

inline std::vector<std::string> gas_solver_names() {
#ifdef HSDPM_HAVE_KINSOL
  return {"implicit_pressure", "kinsol"};
#else
  return {"implicit_pressure"};
#endif
}

inline const hsdpm_model* gas_solver_model(const std::string& name) {
  if (name == "implicit_pressure")
    return hsdpm::sdk::model_descriptor<hsdpm::gas_implicit::ImplicitPressure>();
#ifdef HSDPM_HAVE_KINSOL
  if (name == "kinsol") return hsdpm::sdk::model_descriptor<hsdpm::gas_kinsol::KinsolGas>();
#endif
  throw std::invalid_argument("no gas solver " + name + " in this build");
}

// Test-name suffix for INSTANTIATE_TEST_SUITE_P.
inline std::string solver_param_name(const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

}  // namespace hsdpm::test
