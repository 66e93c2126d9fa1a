// plugins/size_distribution/basic/basic_size_distributions.cpp - the "basic_size_distributions"
// plugin library: uniform (monodisperse), truncated log-normal and normal, Rosin-Rammler, a sieve
// table and mixtures of these; all number distributions, sampled deterministically per index.
#include "size_distribution/basic/lognormal.hpp"
#include "size_distribution/basic/mixture.hpp"
#include "size_distribution/basic/normal.hpp"
#include "size_distribution/basic/rosin_rammler.hpp"
#include "size_distribution/basic/table.hpp"
#include "size_distribution/basic/uniform.hpp"

HSDPM_PLUGIN("basic_size_distributions", "1.1.0", hsdpm::size_distribution_basic::Uniform,
             hsdpm::size_distribution_basic::Lognormal, hsdpm::size_distribution_basic::Normal,
             hsdpm::size_distribution_basic::RosinRammler, hsdpm::size_distribution_basic::Table,
             hsdpm::size_distribution_basic::Mixture)
