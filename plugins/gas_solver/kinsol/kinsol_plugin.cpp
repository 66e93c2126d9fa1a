// plugins/gas_solver/kinsol/kinsol_plugin.cpp - the "kinsol_gas" plugin library: the fully implicit
// Newton-Krylov gas solver on SUNDIALS KINSOL.
#include "gas_solver/kinsol/kinsol_solver.hpp"

HSDPM_PLUGIN("kinsol_gas", "1.1.0", hsdpm::gas_kinsol::KinsolGas)
