// plugins/gas_solver/implicit_pressure/implicit_pressure_plugin.cpp - the "implicit_pressure_gas"
// plugin library: the default gas solver of hsdpm.
#include "gas_solver/implicit_pressure/implicit_pressure.hpp"

HSDPM_PLUGIN("implicit_pressure_gas", "1.0.0", hsdpm::gas_implicit::ImplicitPressure)
