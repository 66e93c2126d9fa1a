// plugins/size_distribution/basic/basic_size_distributions.cpp - the "basic_size_distributions"
// plugin library: uniform (monodisperse) and truncated log-normal number distributions.
#include "size_distribution/basic/lognormal.hpp"
#include "size_distribution/basic/uniform.hpp"

HSDPM_PLUGIN("basic_size_distributions", "1.0.0", hsdpm::size_distribution_basic::Uniform,
             hsdpm::size_distribution_basic::Lognormal)
